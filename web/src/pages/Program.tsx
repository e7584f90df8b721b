// Page 3, "Program": the node editor over the behavior database (the programs paper's Fig. 2).
// The palette is the primitive registry (/api/palette) plus the database's behaviors and the
// branch; blocks are dragged onto the canvas, joined by control arrows (success / failure, a
// branch's true / false) and by typed data wires. While a wire is dragged every input turns
// green or grey by the engine's own rule (/api/program/wires); a refused drop shows the
// engine's reason. Save and Load go through the engine's model (/api/program/xml and
// /api/program/graph), so saved files are what `repertoire program check` reads. Nested
// behaviors open as read-only subgraphs; Plan asks the planner for a goal and runs the plan.
import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import {
  Background,
  Controls,
  ReactFlow,
  ReactFlowProvider,
  applyEdgeChanges,
  applyNodeChanges,
  useReactFlow,
  type Connection,
  type EdgeChange,
  type NodeChange,
  type OnConnectStartParams,
} from "@xyflow/react";
import "@xyflow/react/dist/style.css";
import { getJson, postJson, readFile, writeFile } from "../api";
import {
  EMPTY_META,
  controlEdge,
  freshId,
  fromGraph,
  toBody,
  wireEdge,
  type FlowEdge,
  type FlowNode,
  type ProgramMeta,
} from "../program/graph";
import { EditorContext, ProgramNode, type EditorState, type WireState } from "../program/ProgramNode";
import type {
  BehaviorDoc,
  GraphNode,
  Library,
  Palette,
  PlanAnswer,
  PortDoc,
  ProgramGraph,
} from "../program/types";
import "../program/program.css";

const NODE_TYPES = { block: ProgramNode };
const DRAG_TYPE = "application/x-repertoire-block";
const DB_KEY = "repertoire.program.database";

interface Snapshot {
  nodes: FlowNode[];
  edges: FlowEdge[];
}

interface View {
  label: string;
  prefix: string;
  nodes: FlowNode[];
  edges: FlowEdge[];
}

interface Problem {
  where: string;
  message: string;
}

/** Where the editor keeps a program's node positions (a program file has none): a hidden
 * workspace folder, so the file list stays the user's. */
function layoutFile(program: string): string {
  return `.studio/layout/${program}.json`;
}

function message(err: unknown): string {
  return err instanceof Error ? err.message : String(err);
}

function asPorts(ports: { name: string; type: string; doc: string; required: boolean }[]): PortDoc[] {
  return ports.map((p) => ({ name: p.name, type: p.type, doc: p.doc, required: p.required }));
}

export function ProgramPage() {
  return (
    <ReactFlowProvider>
      <Editor />
    </ReactFlowProvider>
  );
}

function Editor() {
  const flow = useReactFlow();
  const [palette, setPalette] = useState<Palette | null>(null);
  const [files, setFiles] = useState<{ programs: string[]; databases: string[] }>({ programs: [], databases: [] });
  const [dbName, setDbName] = useState<string>("");
  const [library, setLibrary] = useState<Library | null>(null);
  const [robots, setRobots] = useState<{ worlds: string[]; tasks: string[] }>({ worlds: [], tasks: [] });
  const [robot, setRobot] = useState<string>("");

  const [nodes, setNodes] = useState<FlowNode[]>([]);
  const [edges, setEdges] = useState<FlowEdge[]>([]);
  const [meta, setMeta] = useState<ProgramMeta>(EMPTY_META);
  const [stack, setStack] = useState<View[]>([]);
  const [mount, setMount] = useState(0);

  const [wires, setWires] = useState<Record<string, WireState> | null>(null);
  const [controlFrom, setControlFrom] = useState<string | null>(null);
  const [alert, setAlert] = useState("");
  const [status, setStatus] = useState("");
  const [problems, setProblems] = useState<Problem[] | null>(null);
  const [saveName, setSaveName] = useState("program.xml");
  const [loadName, setLoadName] = useState("");

  const [goal, setGoal] = useState("");
  const [planState, setPlanState] = useState("");
  const [planAnswer, setPlanAnswer] = useState<PlanAnswer | null>(null);
  const [planError, setPlanError] = useState("");

  // -- current values for callbacks ---------------------------------------------------------
  const nodesRef = useRef(nodes);
  const edgesRef = useRef(edges);
  const metaRef = useRef(meta);
  nodesRef.current = nodes;
  edgesRef.current = edges;
  metaRef.current = meta;
  const dragToken = useRef(0);

  // -- undo and redo: snapshots of the nodes and edges before each change --------------------
  const past = useRef<Snapshot[]>([]);
  const future = useRef<Snapshot[]>([]);
  const recorded = useRef(false);
  const [, setHistoryTick] = useState(0);

  const record = useCallback(() => {
    if (recorded.current) return; // one step for all the changes of one gesture
    recorded.current = true;
    setTimeout(() => (recorded.current = false), 0);
    past.current.push({ nodes: nodesRef.current, edges: edgesRef.current });
    future.current = [];
    setHistoryTick((t) => t + 1);
  }, []);

  const undo = useCallback(() => {
    const before = past.current.pop();
    if (!before) return;
    future.current.push({ nodes: nodesRef.current, edges: edgesRef.current });
    setNodes(before.nodes);
    setEdges(before.edges);
    setHistoryTick((t) => t + 1);
  }, []);

  const redo = useCallback(() => {
    const after = future.current.pop();
    if (!after) return;
    past.current.push({ nodes: nodesRef.current, edges: edgesRef.current });
    setNodes(after.nodes);
    setEdges(after.edges);
    setHistoryTick((t) => t + 1);
  }, []);

  useEffect(() => {
    const onKey = (e: KeyboardEvent) => {
      const target = e.target as HTMLElement | null;
      if (target && ["INPUT", "TEXTAREA", "SELECT"].includes(target.tagName)) return;
      if (!(e.ctrlKey || e.metaKey)) return;
      const key = e.key.toLowerCase();
      if (key === "z" && !e.shiftKey) {
        e.preventDefault();
        undo();
      } else if ((key === "z" && e.shiftKey) || key === "y") {
        e.preventDefault();
        redo();
      }
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [undo, redo]);

  // -- what the server knows: palette, files, database, robots -------------------------------
  const refreshFiles = useCallback(async () => {
    const found = await getJson<{ programs: string[]; databases: string[] }>("/api/program/files");
    setFiles(found);
    return found;
  }, []);

  useEffect(() => {
    getJson<Palette>("/api/palette").then(setPalette, (e) => setStatus(message(e)));
    getJson<{ worlds: string[]; tasks: string[] }>("/api/program/robots").then(
      (r) => {
        setRobots(r);
        setRobot((now) => now || (r.tasks.length ? `task:${r.tasks[0]}` : `world:${r.worlds[0]}`));
      },
      (e) => setStatus(message(e)),
    );
    refreshFiles().then(
      (found) => {
        const kept = localStorage.getItem(DB_KEY) ?? "";
        setDbName(found.databases.includes(kept) ? kept : (found.databases[0] ?? ""));
        setLoadName((now) => now || (found.programs[0] ?? ""));
      },
      (e) => setStatus(message(e)),
    );
  }, [refreshFiles]);

  useEffect(() => {
    localStorage.setItem(DB_KEY, dbName);
    const query = dbName ? `?database=${encodeURIComponent(dbName)}` : "";
    let current = true; // an answer for a database no longer chosen is dropped
    getJson<Library>(`/api/program/behaviors${query}`).then(
      (lib) => {
        if (!current) return;
        setLibrary(lib);
        setGoal((now) => now || (lib.goals[0] ?? ""));
      },
      (e) => current && setStatus(message(e)),
    );
    return () => {
      current = false;
    };
  }, [dbName]);

  const types = useMemo(() => new Map((palette?.types ?? []).map((t) => [t.name, t])), [palette]);

  // -- the engine's problems with the program, as it is edited -------------------------------
  const body = useMemo(() => toBody(nodes, edges, meta), [nodes, edges, meta]);
  const bodyKey = JSON.stringify(body);
  useEffect(() => {
    if (!body.nodes.length) {
      setProblems(null);
      return;
    }
    let current = true; // only the answer for the graph as it is now is shown
    const timer = setTimeout(() => {
      postJson<{ ok: boolean; problems: Problem[] }>("/api/program/check", {
        graph: body,
        database: dbName || null,
      }).then(
        (answer) => current && setProblems(answer.problems),
        (e) => current && setProblems([{ where: "program", message: message(e) }]),
      );
    }, 300);
    return () => {
      current = false;
      clearTimeout(timer);
    };
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, [bodyKey, dbName]);

  // -- editing -------------------------------------------------------------------------------
  const nested = stack.length > 0;
  const view = nested ? stack[stack.length - 1] : null;

  const onNodesChange = useCallback(
    (changes: NodeChange<FlowNode>[]) => {
      if (view) {
        setStack((s) => s.map((v, i) => (i === s.length - 1 ? { ...v, nodes: applyNodeChanges(changes, v.nodes) } : v)));
        return;
      }
      if (changes.some((c) => c.type === "remove")) record();
      setNodes((ns) => applyNodeChanges(changes, ns));
    },
    [view, record],
  );

  const onEdgesChange = useCallback(
    (changes: EdgeChange<FlowEdge>[]) => {
      if (view) {
        setStack((s) => s.map((v, i) => (i === s.length - 1 ? { ...v, edges: applyEdgeChanges(changes, v.edges) } : v)));
        return;
      }
      if (changes.some((c) => c.type === "remove")) record();
      setEdges((es) => applyEdgeChanges(changes, es));
    },
    [view, record],
  );

  const setValue = useCallback((node: string, port: string, value: string) => {
    setNodes((ns) =>
      ns.map((n) =>
        n.id === node ? { ...n, data: { ...n.data, node: { ...n.data.node, values: { ...n.data.node.values, [port]: value } } } } : n,
      ),
    );
  }, []);

  const setArgs = useCallback(
    (node: string, args: string[]) => {
      record();
      setNodes((ns) => ns.map((n) => (n.id === node ? { ...n, data: { ...n.data, node: { ...n.data.node, args } } } : n)));
    },
    [record],
  );

  const onConnectStart = useCallback(
    (_: unknown, params: OnConnectStartParams) => {
      const token = ++dragToken.current;
      setAlert("");
      if (view || params.handleType !== "source" || !params.nodeId || !params.handleId) return;
      if (params.handleId.startsWith("ctl:")) {
        setControlFrom(params.nodeId);
        return;
      }
      const source = `${params.nodeId}.${params.handleId.slice(4)}`;
      const targets = nodesRef.current
        .filter((n) => n.id !== params.nodeId)
        .flatMap((n) => n.data.node.inputs.map((p) => `${n.id}.${p.name}`));
      if (!targets.length) return;
      postJson<{ targets: Record<string, WireState> }>("/api/program/wires", {
        graph: toBody(nodesRef.current, edgesRef.current, metaRef.current),
        source,
        targets,
        database: dbName || null,
      }).then(
        (answer) => {
          if (token === dragToken.current) setWires(answer.targets);
        },
        (e) => setAlert(message(e)),
      );
    },
    [view, dbName],
  );

  const onConnectEnd = useCallback(() => {
    dragToken.current++;
    setWires(null);
    setControlFrom(null);
  }, []);

  const onConnect = useCallback(
    async (conn: Connection) => {
      if (view) return;
      const sh = conn.sourceHandle ?? "";
      const th = conn.targetHandle ?? "";
      if (sh.startsWith("ctl:")) {
        if (th !== "ctl:in") {
          setAlert("a control arrow goes from an outcome (a node's bottom) to another node's top");
          return;
        }
        record();
        const edge = controlEdge(conn.source, conn.target, sh.slice(4));
        setEdges((es) => [...es.filter((e) => e.id !== edge.id), edge]);
        setAlert("");
        return;
      }
      if (!th.startsWith("in:")) {
        setAlert("a data wire goes from an output (a node's right side) into an input (its left side)");
        return;
      }
      const source = `${conn.source}.${sh.slice(4)}`;
      const target = `${conn.target}.${th.slice(3)}`;
      try {
        const answer = await postJson<{ targets: Record<string, WireState> }>("/api/program/wires", {
          graph: toBody(nodesRef.current, edgesRef.current, metaRef.current),
          source,
          targets: [target],
          database: dbName || null,
        });
        const verdict = answer.targets[target];
        if (!verdict.fits) {
          setAlert(`cannot wire ${source} into ${target}: ${verdict.reason}`);
          return;
        }
        record();
        const edge = wireEdge(source, target);
        setEdges((es) => [...es.filter((e) => e.id !== edge.id), edge]);
        setAlert("");
      } catch (e) {
        setAlert(message(e));
      }
    },
    [view, dbName, record],
  );

  const blockFor = useCallback(
    (kind: string, name: string, id: string): GraphNode | null => {
      const base = { id, kind, primitive: null, behavior: null, control: null, args: [], retries: 0, values: {}, trainable: false, trained: false, problem: "" };
      if (kind === "primitive") {
        const p = palette?.primitives.find((x) => x.name === name);
        return p ? { ...base, primitive: name, inputs: p.inputs, outputs: p.outputs, trainable: p.trainable } : null;
      }
      if (kind === "behavior") {
        const b = library?.behaviors.find((x) => x.name === name);
        return b
          ? {
              ...base,
              behavior: name,
              inputs: asPorts(b.inputs),
              outputs: asPorts(b.outputs),
              trained: b.trained,
              variables: b.variables.map((v) => `${v.name} - ${v.type}`),
            }
          : null;
      }
      const c = library?.controls.find((x) => x.name === name);
      return c ? { ...base, kind: name, control: name, inputs: c.inputs, outputs: c.outputs } : null;
    },
    [palette, library],
  );

  const onDrop = useCallback(
    (event: React.DragEvent) => {
      event.preventDefault();
      if (view) return;
      const raw = event.dataTransfer.getData(DRAG_TYPE);
      if (!raw) return;
      const { kind, name } = JSON.parse(raw) as { kind: string; name: string };
      const id = freshId(name, new Set(nodesRef.current.map((n) => n.id)));
      const block = blockFor(kind, name, id);
      if (!block) return;
      const position = flow.screenToFlowPosition({ x: event.clientX, y: event.clientY });
      record();
      setNodes((ns) => [
        ...ns,
        { id, type: "block", position, data: { node: block, external: {}, start: false, readOnly: false, path: id } },
      ]);
    },
    [view, blockFor, flow, record],
  );

  const onNodeDoubleClick = useCallback(
    (_: unknown, node: FlowNode) => {
      const name = node.data.node.behavior;
      if (!name) return;
      const behavior: BehaviorDoc | undefined = library?.behaviors.find((b) => b.name === name);
      if (!behavior) {
        setStatus(`${name} is not in the database ${dbName || "(none chosen)"}`);
        return;
      }
      if (!behavior.body) {
        setStatus(`${name} has no body yet: the planner knows it, nothing runs it`);
        return;
      }
      const prefix = `${node.data.path}/`;
      const trained = new Set(metaRef.current.training.map((t) => t.node));
      const sub = fromGraph(behavior.body, { readOnly: true, prefix, trained });
      setStack((s) => [...s, { label: `${node.id} (${name})`, prefix, ...sub }]);
      setMount((m) => m + 1);
    },
    [library, dbName],
  );

  // -- the selected block: its id (the name its training is kept under) and retries ------
  const selected = view ? undefined : nodes.find((n) => n.selected);

  const rename = useCallback(
    (old: string, next: string) => {
      if (next === old) return;
      if (!/^[A-Za-z0-9_-]+$/.test(next)) {
        setAlert(`node id ${JSON.stringify(next)} may hold only letters, digits, _ and -`);
        return;
      }
      if (nodesRef.current.some((n) => n.id === next)) {
        setAlert(`a node called ${next} exists already; pick another id`);
        return;
      }
      const swap = (id: string) => (id === old ? next : id);
      record();
      setNodes((ns) =>
        ns.map((n) => (n.id === old ? { ...n, id: next, data: { ...n.data, path: next, node: { ...n.data.node, id: next } } } : n)),
      );
      setEdges((es) =>
        es.map((e) =>
          e.data?.kind === "control"
            ? controlEdge(swap(e.source), swap(e.target), e.data.when ?? "success")
            : wireEdge(`${swap(e.source)}.${(e.sourceHandle ?? "").slice(4)}`, `${swap(e.target)}.${(e.targetHandle ?? "").slice(3)}`),
        ),
      );
      setMeta((m) => ({
        ...m,
        start: swap(m.start),
        training: m.training.map((t) =>
          t.node === old || t.node.startsWith(`${old}/`) ? { ...t, node: next + t.node.slice(old.length) } : t,
        ),
      }));
      setAlert("");
    },
    [record],
  );

  const setRetries = useCallback(
    (node: string, retries: number) => {
      record();
      setNodes((ns) => ns.map((n) => (n.id === node ? { ...n, data: { ...n.data, node: { ...n.data.node, retries } } } : n)));
    },
    [record],
  );

  // -- start marks follow the control arrows -------------------------------------------------
  const shown = useMemo(() => {
    if (view) return view.nodes;
    const start = body.start;
    return nodes.map((n) => (n.data.start === (n.id === start) ? n : { ...n, data: { ...n.data, start: n.id === start } }));
  }, [view, nodes, body.start]);

  // -- files ---------------------------------------------------------------------------------
  const save = useCallback(
    async (name: string, snap?: { nodes: FlowNode[]; edges: FlowEdge[]; meta: ProgramMeta }) => {
      const s = snap ?? { nodes: nodesRef.current, edges: edgesRef.current, meta: metaRef.current };
      const stem = name.split("/").pop()!.replace(/\.xml$/, "") || "program";
      const graph = toBody(s.nodes, s.edges, { ...s.meta, name: stem });
      const { xml } = await postJson<{ xml: string }>("/api/program/xml", graph);
      await writeFile(name, xml);
      const positions = Object.fromEntries(s.nodes.map((n) => [n.id, n.position]));
      await writeFile(layoutFile(name), JSON.stringify({ positions }));
      await refreshFiles();
      setLoadName(name);
      setStatus(`saved ${name}: ${graph.nodes.length} nodes`);
      return name;
    },
    [refreshFiles],
  );

  const show = useCallback((graph: ProgramGraph | (ProgramMeta & { nodes: never[] }), drawn: { nodes: FlowNode[]; edges: FlowEdge[] }) => {
    setMeta({
      name: graph.name,
      doc: graph.doc,
      state: graph.state,
      start: graph.start,
      inputs: graph.inputs,
      outputs: graph.outputs,
      training: graph.training,
    });
    setNodes(drawn.nodes);
    setEdges(drawn.edges);
    setStack([]);
    setMount((m) => m + 1);
  }, []);

  const load = useCallback(
    async (name: string) => {
      try {
        const xml = await readFile(name);
        const graph = await postJson<ProgramGraph>("/api/program/graph", { program: xml, database: dbName || null });
        record();
        const trained = new Set(graph.training.map((t) => t.node));
        const drawn = fromGraph(graph, { readOnly: false, prefix: "", trained });
        const kept = await readFile(layoutFile(name)).then(
          (text) => (JSON.parse(text) as { positions: Record<string, { x: number; y: number }> }).positions,
          () => ({}) as Record<string, { x: number; y: number }>,
        );
        for (const n of drawn.nodes) if (kept[n.id]) n.position = kept[n.id];
        show(graph, drawn);
        setSaveName(name);
        setStatus(`loaded ${name}: ${graph.nodes.length} nodes, ${graph.edges.length} arrows, ${graph.wires.length} wires`);
        setAlert("");
      } catch (e) {
        setStatus(`cannot load ${name}: ${message(e)}`);
      }
    },
    [dbName, record, show],
  );

  const runFile = useCallback(
    async (name: string) => {
      const [kind, value] = robot.split(/:(.*)/s);
      await postJson("/api/runs", { program: name, database: dbName || null, [kind]: value });
      window.location.hash = "#/run";
    },
    [robot, dbName],
  );

  const run = useCallback(async () => {
    try {
      await runFile(await save(saveName));
    } catch (e) {
      setStatus(`cannot run: ${message(e)}`);
    }
  }, [save, saveName, runFile]);

  // -- planning ------------------------------------------------------------------------------
  const plan = useCallback(async () => {
    setPlanError("");
    setPlanAnswer(null);
    try {
      setPlanAnswer(await postJson<PlanAnswer>("/api/plan", { database: dbName, goal, state: planState }));
    } catch (e) {
      setPlanError(message(e));
    }
  }, [dbName, goal, planState]);

  const planProgram = useCallback(() => {
    if (!planAnswer?.graph) return null;
    const g = planAnswer.graph;
    const graph = { ...g, name: "plan", doc: `a plan for ${goal}`, state: planState, training: [] };
    return { graph, drawn: fromGraph(g, { readOnly: false, prefix: "" }) };
  }, [planAnswer, goal, planState]);

  const openPlan = useCallback(() => {
    const p = planProgram();
    if (!p) return;
    record();
    show(p.graph, p.drawn);
    setSaveName("plan.xml");
  }, [planProgram, record, show]);

  const runPlan = useCallback(async () => {
    const p = planProgram();
    if (!p) return;
    try {
      const name = await save("plan.xml", { ...p.drawn, meta: { ...p.graph, inputs: [], outputs: [] } });
      await runFile(name);
    } catch (e) {
      setPlanError(`cannot run the plan: ${message(e)}`);
    }
  }, [planProgram, save, runFile]);

  const editor: EditorState = useMemo(
    () => ({ types, wires, controlFrom, setValue, setArgs }),
    [types, wires, controlFrom, setValue, setArgs],
  );

  const drag = (kind: string, name: string) => (e: React.DragEvent) => {
    e.dataTransfer.setData(DRAG_TYPE, JSON.stringify({ kind, name }));
    e.dataTransfer.effectAllowed = "move";
  };

  return (
    <div className="program-page">
      <div className="program-toolbar">
        <button data-testid="undo" onClick={undo} disabled={nested || !past.current.length} title="undo (Ctrl+Z)">
          Undo
        </button>
        <button data-testid="redo" onClick={redo} disabled={nested || !future.current.length} title="redo (Ctrl+Shift+Z)">
          Redo
        </button>
        <span className="sep" />
        <label>
          file <input data-testid="save-name" value={saveName} onChange={(e) => setSaveName(e.target.value)} size={16} />
        </label>
        <button data-testid="save" onClick={() => save(saveName).catch((e) => setStatus(`cannot save: ${message(e)}`))} disabled={!nodes.length}>
          Save
        </button>
        <span className="sep" />
        <select data-testid="load-name" aria-label="program to load" value={loadName} onChange={(e) => setLoadName(e.target.value)}>
          {!files.programs.length && <option value="">(no programs)</option>}
          {files.programs.map((f) => (
            <option key={f}>{f}</option>
          ))}
        </select>
        <button data-testid="load" onClick={() => load(loadName)} disabled={!loadName}>
          Load
        </button>
        <span className="sep" />
        <label>
          database{" "}
          <select data-testid="database" value={dbName} onChange={(e) => setDbName(e.target.value)}>
            <option value="">(none)</option>
            {files.databases.map((f) => (
              <option key={f}>{f}</option>
            ))}
          </select>
        </label>
        <label>
          robot{" "}
          <select data-testid="robot" value={robot} onChange={(e) => setRobot(e.target.value)}>
            {robots.tasks.map((t) => (
              <option key={t} value={`task:${t}`}>
                manipulator: {t}
              </option>
            ))}
            {robots.worlds.map((w) => (
              <option key={w} value={`world:${w}`}>
                mobile: {w}
              </option>
            ))}
          </select>
        </label>
        <button className="primary" data-testid="run" onClick={run} disabled={!nodes.length || !robot}>
          Run
        </button>
        <label className="state">
          start state{" "}
          <input
            data-testid="program-state"
            value={meta.state}
            placeholder="facts, e.g. (at table)"
            onChange={(e) => setMeta((m) => ({ ...m, state: e.target.value }))}
          />
        </label>
      </div>
      <div role="alert" data-testid="wire-alert" className="program-alert">
        {alert}
      </div>
      <div role="status" data-testid="program-status" className="program-status">
        {status}
      </div>
      <div className="program-main">
        <aside className="program-palette panel" data-testid="palette">
          <h3>Primitives</h3>
          {palette?.primitives.map((p) => (
            <div
              key={p.name}
              className="palette-item"
              draggable
              onDragStart={drag("primitive", p.name)}
              data-testid={`palette-${p.name}`}
              title={`${p.doc}\nrobot: ${p.robot}${p.trainable ? `\ntaught by: ${p.demonstration?.prompt}` : ""}`}
            >
              {p.name}
              {p.trainable && <span className="palette-trainable">teach</span>}
            </div>
          ))}
          <h3>Behaviors{library?.database ? ` (${library.database})` : ""}</h3>
          {!library?.behaviors.length && <div className="muted">choose a database</div>}
          {library?.behaviors.map((b) => (
            <div
              key={b.name}
              className="palette-item behavior"
              draggable
              onDragStart={drag("behavior", b.name)}
              data-testid={`palette-${b.name}`}
              title={`${b.doc}${b.precond.length ? `\nneeds: ${b.precond.join(" ")}` : ""}${b.effect.length ? `\nmakes: ${b.effect.join(" ")}` : ""}`}
            >
              {b.name}
            </div>
          ))}
          <h3>Control</h3>
          {library?.controls.map((c) => (
            <div
              key={c.name}
              className="palette-item control"
              draggable
              onDragStart={drag("control", c.name)}
              data-testid={`palette-${c.name}`}
              title={c.doc}
            >
              {c.name}
            </div>
          ))}
          <h3>Port types</h3>
          <ul className="legend" data-testid="legend">
            {palette?.types.map((t) => (
              <li key={t.name} title={t.doc}>
                <b>{t.name}</b>
                {t.parent && t.parent !== "Any" ? ` < ${t.parent}` : ""}: {t.doc}
              </li>
            ))}
          </ul>
        </aside>
        <div className="program-canvas panel" onDragOver={(e) => e.preventDefault()} onDrop={onDrop} data-testid="canvas">
          <nav className="breadcrumb" aria-label="breadcrumb" data-testid="breadcrumb">
            <button className="crumb" onClick={() => { setStack([]); setMount((m) => m + 1); }} disabled={!nested}>
              {meta.name || "program"}
            </button>
            {stack.map((v, i) => (
              <span key={i}>
                {" › "}
                <button
                  className="crumb"
                  disabled={i === stack.length - 1}
                  onClick={() => {
                    setStack((s) => s.slice(0, i + 1));
                    setMount((m) => m + 1);
                  }}
                >
                  {v.label}
                </button>
              </span>
            ))}
            {nested && <span className="muted"> (read-only: a behavior of the database)</span>}
          </nav>
          <EditorContext.Provider value={editor}>
            <ReactFlow<FlowNode, FlowEdge>
              key={mount}
              nodes={shown}
              edges={view ? view.edges : edges}
              nodeTypes={NODE_TYPES}
              onNodesChange={onNodesChange}
              onEdgesChange={onEdgesChange}
              onConnect={onConnect}
              onConnectStart={onConnectStart}
              onConnectEnd={onConnectEnd}
              onNodeDragStart={() => !view && record()}
              onNodeDoubleClick={onNodeDoubleClick}
              nodesDraggable={!nested}
              nodesConnectable={!nested}
              elementsSelectable
              deleteKeyCode={nested ? null : ["Backspace", "Delete"]}
              zoomOnDoubleClick={false}
              fitView={mount > 0}
              fitViewOptions={{ maxZoom: 1 }}
              proOptions={{ hideAttribution: true }}
            >
              <Background />
              <Controls showInteractive={false} />
            </ReactFlow>
          </EditorContext.Provider>
        </div>
      </div>
      <div className="program-bottom">
        <section className="panel program-inspector" data-testid="inspector">
          <h3>Block</h3>
          {selected ? (
            <Inspector
              key={selected.id}
              node={selected}
              doc={
                palette?.primitives.find((p) => p.name === selected.data.node.primitive)?.doc ??
                library?.behaviors.find((b) => b.name === selected.data.node.behavior)?.doc ??
                library?.controls.find((c) => c.name === selected.data.node.control)?.doc ??
                ""
              }
              rename={rename}
              setRetries={setRetries}
            />
          ) : (
            <div className="muted">click a block to name it; Delete removes what is selected</div>
          )}
        </section>
        <section className="panel program-problems" data-testid="problems">
          <h3>Check</h3>
          {problems === null ? (
            <div className="muted">drag blocks from the palette onto the canvas</div>
          ) : problems.length === 0 ? (
            <div className="ok">the program can run</div>
          ) : (
            <ul>
              {problems.map((p, i) => (
                <li key={i}>
                  <code>{p.where}</code>: {p.message}
                </li>
              ))}
            </ul>
          )}
        </section>
        <section className="panel program-plan" data-testid="plan">
          <h3>Plan</h3>
          <label>
            goal{" "}
            <input list="program-goals" data-testid="plan-goal" value={goal} onChange={(e) => setGoal(e.target.value)} placeholder="facts, e.g. (poured)" />
            <datalist id="program-goals">
              {library?.goals.map((g) => (
                <option key={g} value={g} />
              ))}
            </datalist>
          </label>{" "}
          <label>
            from{" "}
            <input data-testid="plan-state" value={planState} onChange={(e) => setPlanState(e.target.value)} placeholder="start facts, e.g. (at office)" />
          </label>{" "}
          <button data-testid="plan-button" onClick={plan} disabled={!dbName || !goal}>
            Plan
          </button>
          {planError && (
            <div className="error" data-testid="plan-error">
              {planError}
            </div>
          )}
          {planAnswer && (
            <div>
              <ol data-testid="plan-steps">
                {planAnswer.plan.map((s, i) => (
                  <li key={i}>
                    {s[0]}
                    {s.length > 1 && <span className="muted"> {s.slice(1).join(" ")}</span>}
                  </li>
                ))}
              </ol>
              {!planAnswer.plan.length && <div>the goal holds already: nothing to do</div>}
              <div className="muted">
                cost {planAnswer.cost}, {planAnswer.valid ? "valid" : "not validated"}, by {planAnswer.planner} in {planAnswer.seconds} s
              </div>
              <button data-testid="plan-open" onClick={openPlan} disabled={!planAnswer.graph}>
                Open in the editor
              </button>{" "}
              <button className="primary" data-testid="plan-run" onClick={runPlan} disabled={!planAnswer.graph || !robot}>
                Run the plan
              </button>
            </div>
          )}
        </section>
      </div>
    </div>
  );
}

/** The selected block's id and retries, kept when the field is left or Enter is pressed. */
function Inspector({
  node,
  doc,
  rename,
  setRetries,
}: {
  node: FlowNode;
  doc: string;
  rename: (old: string, next: string) => void;
  setRetries: (node: string, retries: number) => void;
}) {
  const [id, setId] = useState(node.id);
  const [retries, setRetriesText] = useState(String(node.data.node.retries));
  const n = node.data.node;
  const commitRetries = () => {
    const value = Number(retries);
    if (Number.isInteger(value) && value >= 0 && value !== n.retries) setRetries(node.id, value);
    else setRetriesText(String(n.retries));
  };
  return (
    <div className="inspector">
      <div>
        <b>{n.primitive ?? n.behavior ?? n.control}</b> <span className="muted">{doc}</span>
      </div>
      <label>
        id{" "}
        <input
          data-testid="node-id"
          value={id}
          onChange={(e) => setId(e.target.value)}
          onBlur={() => rename(node.id, id.trim())}
          onKeyDown={(e) => e.key === "Enter" && rename(node.id, id.trim())}
        />
      </label>{" "}
      <label title="how often a failing block is run again before its failure counts">
        retries{" "}
        <input
          data-testid="node-retries"
          type="number"
          min={0}
          value={retries}
          onChange={(e) => setRetriesText(e.target.value)}
          onBlur={commitRetries}
          onKeyDown={(e) => e.key === "Enter" && commitRetries()}
          style={{ width: 50 }}
        />
      </label>
    </div>
  );
}
