// The live graph: the program's nodes and wires (top level, from its XML), and the nodes the run
// went into (nested behaviors' and planned steps', from the events) below the node they are in,
// each coloured by its status; the path taken is listed in order beneath.
import { useMemo } from "react";
import { Background, MarkerType, Position, ReactFlow, type Edge, type Node } from "@xyflow/react";
import "@xyflow/react/dist/style.css";
import type { Folded, NodeStatus } from "./events";
import type { ProgramShape } from "./program";

const WORDS: Record<NodeStatus, string> = {
  RUNNING: "running",
  SUCCESS: "succeeded",
  FAILURE: "failed",
  NEEDS_DEMONSTRATION: "waiting for training",
  IDLE: "not run",
};

function topOf(path: string): string {
  return path.split(/[/@]/)[0];
}

function layout(shape: ProgramShape | null, folded: Folded): { nodes: Node[]; edges: Edge[] } {
  const top = shape?.nodes ?? [];
  const depth: Record<string, number> = {};
  if (shape) {
    const queue = [shape.start];
    depth[shape.start] = 0;
    while (queue.length) {
      const id = queue.shift() as string;
      for (const e of shape.edges.filter((e) => e.from === id)) {
        if (depth[e.to] === undefined) {
          depth[e.to] = depth[id] + 1;
          queue.push(e.to);
        }
      }
    }
  }
  const column: Record<number, number> = {};
  const place: Record<string, { x: number; y: number }> = {};
  const known = new Set(top.map((n) => n.id));
  for (const n of top) {
    const d = depth[n.id] ?? Object.keys(depth).length;
    const row = column[d] ?? 0;
    column[d] = row + 1;
    place[n.id] = { x: d * 220, y: row * 90 };
  }
  const nested = folded.path.filter((p) => !known.has(p));
  const under: Record<string, number> = {};
  const nodes: Node[] = [];
  const status = (id: string): NodeStatus => folded.statuses[id] ?? "IDLE";
  const label = (id: string, name: string, ref: string) => (
    <div className="run-node-label" data-node={id} data-status={status(id)}>
      <strong>{name}</strong>
      <span>{ref}</span>
      <em>{WORDS[status(id)]}</em>
    </div>
  );
  for (const n of top) {
    nodes.push({
      id: n.id,
      position: place[n.id],
      sourcePosition: Position.Right,
      targetPosition: Position.Left,
      data: { label: label(n.id, n.id, n.ref) },
      className: `run-node status-${status(n.id)}`,
      draggable: false,
    });
  }
  const edges: Edge[] = (shape?.edges ?? []).map((e, i) => ({
    id: `e${i}`,
    source: e.from,
    target: e.to,
    label: e.when === "success" ? undefined : e.when,
    markerEnd: { type: MarkerType.ArrowClosed },
    animated: status(e.from) === "SUCCESS" && status(e.to) !== "IDLE",
  }));
  let previous: Record<string, string> = {};
  for (const p of nested) {
    const parent = known.has(topOf(p)) ? topOf(p) : "";
    const base = place[parent] ?? { x: 0, y: 0 };
    const k = under[parent] ?? 0;
    under[parent] = k + 1;
    const name = p.slice(parent.length).replace(/^[/@]/, "");
    nodes.push({
      id: p,
      position: { x: base.x + 30 + (k % 3) * 10, y: base.y + 110 + k * 80 },
      data: { label: label(p, name, folded.refs[p] ?? "") },
      className: `run-node nested status-${status(p)}`,
      draggable: false,
    });
    const before = previous[parent] ?? parent;
    if (before) {
      edges.push({
        id: `n-${p}`,
        source: before,
        target: p,
        style: { strokeDasharray: "4 3" },
        markerEnd: { type: MarkerType.ArrowClosed },
      });
    }
    previous = { ...previous, [parent]: p };
  }
  return { nodes, edges };
}

export function RunGraph({ shape, folded }: { shape: ProgramShape | null; folded: Folded }) {
  const { nodes, edges } = useMemo(() => layout(shape, folded), [shape, folded]);
  return (
    <div className="run-graph panel" aria-label="live graph">
      <div className="run-graph-canvas">
        <ReactFlow
          key={nodes.map((n) => n.id).join(" ")}
          nodes={nodes}
          edges={edges}
          fitView
          fitViewOptions={{ padding: 0.2, maxZoom: 1.2 }}
          nodesConnectable={false}
          elementsSelectable={false}
          proOptions={{ hideAttribution: true }}
        >
          <Background gap={24} />
        </ReactFlow>
      </div>
      <div className="run-path" aria-label="path taken">
        Path taken:{" "}
        {folded.path.length ? (
          folded.path.map((p, i) => (
            <span key={`${p}-${i}`} className={`run-step status-${folded.statuses[p] ?? "IDLE"}`}>
              {i > 0 ? " → " : ""}
              {p}
            </span>
          ))
        ) : (
          <span className="muted">nothing yet</span>
        )}
      </div>
    </div>
  );
}
