// The run's events (WS /ws/events) folded into what the Run page shows: each node's status, the
// path taken (nodes in the order they started), the behaviors met (for feedback) and the log.

export type RunEvent = { event: string; timestamp?: number; [key: string]: unknown };

export type TrainingRequest = {
  node: string;
  primitive: string;
  kind: string;
  prompt: string;
  robot: string;
};

export type Teaching = { node: string; kind: string; steps: number; seconds: number };

export type RunState = {
  status: string;
  events: number;
  request: TrainingRequest | null;
  error: string;
  robot?: string | null;
  program?: string | null;
  teaching?: Teaching | null;
};

export type NodeStatus = "RUNNING" | "SUCCESS" | "FAILURE" | "NEEDS_DEMONSTRATION" | "IDLE";

export type Folded = {
  statuses: Record<string, NodeStatus>;
  path: string[]; // node paths in the order they (first) started
  refs: Record<string, string>; // node path -> primitive or behavior name
  behaviors: string[];
};

export function fold(events: RunEvent[]): Folded {
  const statuses: Record<string, NodeStatus> = {};
  const path: string[] = [];
  const refs: Record<string, string> = {};
  const behaviors: string[] = [];
  const visit = (node: string) => {
    if (path[path.length - 1] !== node) path.push(node);
  };
  for (const e of events) {
    const node = typeof e.node === "string" ? e.node : "";
    if (e.event === "node_started" && node) {
      statuses[node] = "RUNNING";
      visit(node);
      if (typeof e.ref === "string") {
        refs[node] = e.ref;
        if (e.kind === "behavior" && !behaviors.includes(e.ref)) behaviors.push(e.ref);
      }
    } else if (e.event === "node_finished" && node) {
      statuses[node] = (String(e.status) as NodeStatus) || "SUCCESS";
      if (!path.includes(node)) visit(node);
    } else if (e.event === "training_requested" && node) {
      statuses[node] = "NEEDS_DEMONSTRATION";
      if (typeof e.primitive === "string") refs[node] = e.primitive;
    } else if (e.event === "plan" && Array.isArray(e.plan)) {
      for (const step of e.plan as unknown[][]) {
        const name = String(step[0] ?? "");
        if (name && !behaviors.includes(name)) behaviors.push(name);
      }
    }
  }
  return { statuses, path, refs, behaviors };
}

/** One event as a line of the log. */
export function describe(e: RunEvent): string {
  const t = typeof e.timestamp === "number" ? `${e.timestamp.toFixed(2)} s` : "";
  const skip = new Set(["event", "timestamp", "behaviours", "visited_path"]);
  const rest = Object.entries(e)
    .filter(([k]) => !skip.has(k))
    .map(([k, v]) => `${k}=${typeof v === "string" ? v : JSON.stringify(v)}`)
    .join(" ");
  return `${t.padStart(9)}  ${e.event}  ${rest}`;
}
