// A workspace program's top level (its NODEs and NEXT wires), read from its XML in the browser,
// to draw the live graph the run's events colour in.

export type ProgramNode = { id: string; ref: string; kind: "primitive" | "behavior" | "control" };
export type ProgramEdge = { from: string; to: string; when: string };
export type ProgramShape = { name: string; start: string; nodes: ProgramNode[]; edges: ProgramEdge[] };

export function parseProgram(xml: string): ProgramShape | null {
  const doc = new DOMParser().parseFromString(xml, "application/xml");
  const root = doc.documentElement;
  if (!root || root.nodeName !== "PROGRAM") return null;
  const body = Array.from(root.children).find((c) => c.nodeName === "BODY");
  if (!body) return null;
  const nodes: ProgramNode[] = [];
  const edges: ProgramEdge[] = [];
  for (const child of Array.from(body.children)) {
    if (child.nodeName === "NODE") {
      const primitive = child.getAttribute("primitive");
      const behavior = child.getAttribute("behavior");
      nodes.push({
        id: child.getAttribute("id") ?? "?",
        ref: primitive ?? behavior ?? child.getAttribute("control") ?? "",
        kind: primitive ? "primitive" : behavior ? "behavior" : "control",
      });
    } else if (child.nodeName === "NEXT") {
      edges.push({
        from: child.getAttribute("from") ?? "",
        to: child.getAttribute("to") ?? "",
        when: child.getAttribute("when") ?? "success",
      });
    }
  }
  return {
    name: root.getAttribute("name") ?? "",
    start: body.getAttribute("start") ?? nodes[0]?.id ?? "",
    nodes,
    edges,
  };
}
