// The shapes the Program page's endpoints answer (src/repertoire/web/program_routes.py and
// /api/palette): the engine's program model in JSON.

export interface PortDoc {
  name: string;
  type: string;
  doc: string;
  required: boolean;
  default?: string | null;
}

export interface TypeDoc {
  name: string;
  parent: string | null;
  doc: string;
  literal: boolean;
  example: string;
}

export interface PrimitiveDoc {
  name: string;
  doc: string;
  robot: string;
  inputs: PortDoc[];
  outputs: PortDoc[];
  trainable: boolean;
  demonstration: { kind: string; prompt: string } | null;
}

export interface Palette {
  primitives: PrimitiveDoc[];
  types: TypeDoc[];
}

/** One node of a body graph, as /api/program/graph answers it. */
export interface GraphNode {
  id: string;
  kind: string;
  primitive: string | null;
  behavior: string | null;
  control: string | null;
  args: string[];
  retries: number;
  inputs: PortDoc[];
  outputs: PortDoc[];
  values: Record<string, string>;
  trainable: boolean;
  trained: boolean;
  problem: string;
  /** a nested behavior's VARIABLES ("from - place"), which the node's args bind */
  variables?: string[];
}

export interface InterfacePort {
  name: string;
  type: string;
  doc: string;
  source: string | null;
  required: boolean;
}

export interface Training {
  node: string;
  source: string;
  sha256: string;
  values: Record<string, string>;
}

export interface BodyGraph {
  start: string;
  nodes: GraphNode[];
  edges: { source: string; target: string; when: string }[];
  wires: { source: string; target: string }[];
  inputs: InterfacePort[];
  outputs: InterfacePort[];
}

export interface ProgramGraph extends BodyGraph {
  name: string;
  doc: string;
  state: string;
  training: Training[];
}

export interface BehaviorDoc {
  name: string;
  doc: string;
  cost: number;
  variables: { name: string; type: string }[];
  precond: string[];
  effect: string[];
  trained: boolean;
  inputs: InterfacePort[];
  outputs: InterfacePort[];
  body: BodyGraph | null;
}

export interface ControlDoc {
  name: string;
  doc: string;
  inputs: PortDoc[];
  outputs: PortDoc[];
  edges: string[];
}

export interface Library {
  database: string | null;
  behaviors: BehaviorDoc[];
  controls: ControlDoc[];
  predicates: string[];
  constants: { name: string; type: string }[];
  goals: string[];
}

export interface PlanAnswer {
  plan: string[][];
  valid: boolean;
  planner: string;
  cost: number;
  seconds: number;
  graph: BodyGraph | null;
}

/** What the request bodies carry for one node (the engine's Node). */
export interface NodeBody {
  id: string;
  primitive: string | null;
  behavior: string | null;
  control: string | null;
  args: string[];
  retries: number;
  inputs: { port: string; source?: string | null; value?: string | null }[];
}

export interface GraphBody {
  name: string;
  doc: string;
  state: string;
  start: string;
  nodes: NodeBody[];
  edges: { source: string; target: string; when: string }[];
  inputs: InterfacePort[];
  outputs: InterfacePort[];
  training: Training[];
}
