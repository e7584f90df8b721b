// The editor's React Flow nodes and edges <-> the engine's program model (the endpoints' JSON).
// Control arrows leave a node's bottom handles (success, failure; a branch's true, false) and
// enter its top one ("ctl:in"); data wires go from an output handle ("out:PORT", right) to an
// input handle ("in:PORT", left). Edge ids are stable: one control edge per (node, outcome),
// one wire per input, as the engine allows.
import type { Edge, Node } from "@xyflow/react";
import type { BodyGraph, GraphBody, GraphNode, InterfacePort, Training } from "./types";

export interface NodeData extends Record<string, unknown> {
  node: GraphNode;
  /** inputs wired from the program's own inputs ("$name"), kept as loaded */
  external: Record<string, string>;
  start: boolean;
  readOnly: boolean;
  /** the node's path from the program (nested views: "left/servo"), for training marks */
  path: string;
}

export type FlowNode = Node<NodeData, "block">;

export interface EdgeData extends Record<string, unknown> {
  kind: "control" | "wire";
  when?: string;
}

export type FlowEdge = Edge<EdgeData>;

/** What a program holds besides its drawn nodes and edges (kept through an edit). */
export interface ProgramMeta {
  name: string;
  doc: string;
  state: string;
  start: string;
  inputs: InterfacePort[];
  outputs: InterfacePort[];
  training: Training[];
}

export const EMPTY_META: ProgramMeta = {
  name: "program",
  doc: "",
  state: "",
  start: "",
  inputs: [],
  outputs: [],
  training: [],
};

export function controlEdge(source: string, target: string, when: string): FlowEdge {
  return {
    id: `c:${source}:${when}`,
    source,
    target,
    sourceHandle: `ctl:${when}`,
    targetHandle: "ctl:in",
    data: { kind: "control", when },
    type: "smoothstep",
    label: when === "success" ? undefined : when,
    className: `ctl ctl-${when}`,
  };
}

export function wireEdge(source: string, target: string): FlowEdge {
  const [sourceNode, sourcePort] = splitPort(source);
  const [targetNode, targetPort] = splitPort(target);
  return {
    id: `w:${target}`,
    source: sourceNode,
    target: targetNode,
    sourceHandle: `out:${sourcePort}`,
    targetHandle: `in:${targetPort}`,
    data: { kind: "wire" },
    className: "wire",
  };
}

/** "node.port" -> [node, port] (the port after the last dot, as the engine splits it). */
export function splitPort(ref: string): [string, string] {
  const dot = ref.lastIndexOf(".");
  return [ref.slice(0, dot), ref.slice(dot + 1)];
}

/** A fresh node id for a block running NAME: "move_arm", then "move_arm-2", ... */
export function freshId(name: string, taken: Set<string>): string {
  const base = name.toLowerCase().replace(/[^a-z0-9_-]/g, "_") || "node";
  if (!taken.has(base)) return base;
  for (let i = 2; ; i++) if (!taken.has(`${base}-${i}`)) return `${base}-${i}`;
}

/** Positions for a loaded graph: one column per control step from the start, one row per
 * node in that column. */
export function layout(graph: BodyGraph): Record<string, { x: number; y: number }> {
  const depth: Record<string, number> = {};
  const ids = graph.nodes.map((n) => n.id);
  const roots = [graph.start, ...ids.filter((id) => !graph.edges.some((e) => e.target === id))];
  for (const root of roots) {
    if (!ids.includes(root) || root in depth) continue;
    depth[root] = 0;
    const todo = [root];
    while (todo.length) {
      const at = todo.shift()!;
      for (const e of graph.edges) {
        if (e.source === at && ids.includes(e.target) && !(e.target in depth)) {
          depth[e.target] = depth[at] + 1;
          todo.push(e.target);
        }
      }
    }
  }
  for (const id of ids) if (!(id in depth)) depth[id] = 0;
  const rows: Record<number, number> = {};
  const at: Record<string, { x: number; y: number }> = {};
  for (const id of ids) {
    const d = depth[id];
    const row = rows[d] ?? 0;
    rows[d] = row + 1;
    at[id] = { x: d * 290, y: row * 230 };
  }
  return at;
}

/** A body graph from the server as React Flow nodes and edges. */
export function fromGraph(
  graph: BodyGraph,
  opts: { readOnly: boolean; prefix: string; trained?: Set<string> },
): { nodes: FlowNode[]; edges: FlowEdge[] } {
  const at = layout(graph);
  const nodes: FlowNode[] = graph.nodes.map((n) => {
    const external: Record<string, string> = {};
    for (const w of graph.wires)
      if (w.source.startsWith("$") && splitPort(w.target)[0] === n.id)
        external[splitPort(w.target)[1]] = w.source;
    const path = `${opts.prefix}${n.id}`;
    return {
      id: n.id,
      type: "block",
      position: at[n.id],
      data: {
        node: { ...n, trained: n.trained || (opts.trained?.has(path) ?? false) },
        external,
        start: n.id === graph.start,
        readOnly: opts.readOnly,
        path,
      },
      draggable: !opts.readOnly,
      connectable: !opts.readOnly,
      deletable: !opts.readOnly,
    };
  });
  const edges: FlowEdge[] = [
    ...graph.edges.map((e) => controlEdge(e.source, e.target, e.when)),
    ...graph.wires.filter((w) => !w.source.startsWith("$")).map((w) => wireEdge(w.source, w.target)),
  ];
  return { nodes, edges };
}

/** The start node: the loaded one while nothing leads into it, else the first node no
 * control arrow enters. */
export function startOf(nodes: FlowNode[], edges: FlowEdge[], wanted: string): string {
  const entered = new Set(edges.filter((e) => e.data?.kind === "control").map((e) => e.target));
  if (nodes.some((n) => n.id === wanted) && !entered.has(wanted)) return wanted;
  return (nodes.find((n) => !entered.has(n.id)) ?? nodes[0])?.id ?? "";
}

/** The editor's nodes and edges as a request body (the engine's Program). */
export function toBody(nodes: FlowNode[], edges: FlowEdge[], meta: ProgramMeta): GraphBody {
  const ids = new Set(nodes.map((n) => n.id));
  return {
    name: meta.name,
    doc: meta.doc,
    state: meta.state,
    start: startOf(nodes, edges, meta.start),
    nodes: nodes.map(({ id, data }) => {
      const n = data.node;
      const inputs: GraphBody["nodes"][number]["inputs"] = [];
      for (const e of edges) {
        if (e.data?.kind === "wire" && e.target === id) {
          inputs.push({
            port: (e.targetHandle ?? "").slice(3),
            source: `${e.source}.${(e.sourceHandle ?? "").slice(4)}`,
          });
        }
      }
      for (const [port, source] of Object.entries(data.external))
        if (!inputs.some((i) => i.port === port)) inputs.push({ port, source });
      for (const [port, value] of Object.entries(n.values))
        if (value !== "" && !inputs.some((i) => i.port === port)) inputs.push({ port, value });
      return {
        id,
        primitive: n.primitive,
        behavior: n.behavior,
        control: n.control,
        args: n.args,
        retries: n.retries,
        inputs,
      };
    }),
    edges: edges
      .filter((e) => e.data?.kind === "control" && ids.has(e.source) && ids.has(e.target))
      .map((e) => ({ source: e.source, target: e.target, when: e.data?.when ?? "success" })),
    inputs: meta.inputs,
    outputs: meta.outputs,
    training: meta.training,
  };
}
