// What the Teach (mobile robot) endpoints answer (src/repertoire/web/teach_mobile.py).

export interface WorldRow {
  name: string;
  description: string;
  size: string;
}

export interface WorldInfo {
  world: string;
  name: string;
  description: string;
  bounds: [number, number, number, number];
  resolution: number;
  shape: [number, number];
  targets: { x: number; y: number; color: string }[];
  start: [number, number, number];
  robot: { name: string; length: number; width: number };
  laser: { origin: [number, number]; angles: number[]; max_range: number };
  sonar: { origins: [number, number][]; angles: number[]; cone: number; max_range: number };
  rate: number;
}

export interface Vote {
  name: string;
  active: boolean;
  x: number;
  y: number;
}

export interface Frame {
  type: "frame";
  world: string;
  mode: Mode;
  t: number;
  pose: [number, number, number];
  command: [number, number];
  velocity: [number, number];
  laser: number[];
  sonar: number[];
  blobs: { color: string; bearing: number; range: number }[];
  votes: Vote[];
  collision: boolean;
  rows: number;
  sent: number;
}

export type Mode = "idle" | "driving" | "recording" | "running";

export interface RunFigures {
  reached_goal: boolean;
  collisions: number;
  steps: number;
  path_length_m: number;
  min_clearance_m: number;
  final_pose: number[];
}

export interface SessionState {
  mode: Mode;
  world: string | null;
  rows: number;
  notice: string | null;
  pending: { rows: number; summary: RunFigures } | null;
  last_run: (RunFigures & { policy: string; world: string }) | null;
  command: [number, number];
}

export interface DemoRow {
  name: string;
  rows: number;
  world: string | null;
  teacher: string | null;
}

export interface ContextWeights {
  id: string;
  context: string;
  active: string[];
  weights: Record<string, number>;
  spread: Record<string, number>;
  samples: number;
  agreement: number;
  uses_default: boolean;
}

export interface ContextPosterior {
  id: string;
  context: string;
  names: string[];
  steps: number;
  step: number[];
  estimates: number[][];
  spread: number[][];
}

export interface LearnResult {
  method: string;
  primitives: string[];
  contexts: number;
  agreement: Record<string, number>;
  weights: ContextWeights[];
  posterior: ContextPosterior[];
}

export interface LearnState {
  status: "idle" | "learning" | "done" | "failed";
  fraction: number;
  demonstrations: string[];
  policy: string | null;
  error: string | null;
  warnings: string[];
  result: LearnResult | null;
}

/** One colour per primitive, the same on the canvas, the table and the posterior plot. */
export const PRIMITIVE_COLORS: Record<string, string> = {
  avoid: "#d62728",
  attract: "#2ca02c",
  wander: "#7f7f7f",
  "wander-left": "#1f77b4",
  "wander-right": "#ff7f0e",
  "wall-attract": "#9467bd",
  "wall-attract-left": "#17becf",
  "wall-attract-right": "#bcbd22",
  "sonar-avoid": "#8c564b",
};

export function colorOf(name: string): string {
  return PRIMITIVE_COLORS[name] ?? "#e377c2";
}
