// Page 4, "Run": start a workspace program on the robot, watch it live (its graph coloured by
// the executor's events, the path taken, the robot's camera, the event log), give the
// demonstrations it stops for, and reward or penalise its behaviors (skill refinement).
import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import { getJson, listFiles, postJson, readFile, socket } from "../api";
import { Camera } from "../run/Camera";
import { describe, fold, type RunEvent, type RunState } from "../run/events";
import { parseProgram, type ProgramShape } from "../run/program";
import { RunGraph } from "../run/RunGraph";
import { Teach } from "../run/Teach";
import "../run/run.css";

const FALLBACK_WORLDS = ["open-room", "two-corridors", "t-junction", "corridor-floor"];
const FALLBACK_TASKS = ["door", "window", "table", "household"];

type Robots = { worlds: string[]; tasks: string[] };

export function RunPage() {
  const [files, setFiles] = useState<string[]>([]);
  const [robots, setRobots] = useState<Robots>({ worlds: FALLBACK_WORLDS, tasks: FALLBACK_TASKS });
  const [program, setProgram] = useState("");
  const [database, setDatabase] = useState("");
  const [robot, setRobot] = useState("world:open-room");
  const [seed, setSeed] = useState(0);
  const [state, setState] = useState<RunState | null>(null);
  const [events, setEvents] = useState<RunEvent[]>([]);
  const [shape, setShape] = useState<ProgramShape | null>(null);
  const [error, setError] = useState("");
  const [note, setNote] = useState("");
  const [behavior, setBehavior] = useState("");
  const [height, setHeight] = useState(0);
  const live = useRef<WebSocket | null>(null);

  const refreshFiles = useCallback(() => {
    listFiles()
      .then(setFiles)
      .catch(() => {});
  }, []);

  // follow the run's events: the server replays them from the first, then closes when the run
  // is no longer running (paused or finished), answering its status last
  const watch = useCallback(() => {
    if (live.current && live.current.readyState <= WebSocket.OPEN) return;
    const ws = socket("/ws/events");
    live.current = ws;
    const seen: RunEvent[] = [];
    ws.onmessage = (message) => {
      const event = JSON.parse(message.data) as RunEvent & RunState;
      if (event.event === "idle") {
        setState(event);
        refreshFiles();
        return;
      }
      seen.push(event);
      setEvents([...seen]);
      setState((s) => ({ ...(s ?? { events: 0, request: null, error: "" }), status: "running" }));
    };
    ws.onclose = () => {
      if (live.current === ws) live.current = null;
    };
  }, [refreshFiles]);

  useEffect(() => {
    refreshFiles();
    getJson<Robots>("/api/program/robots")
      .then((r) => r.worlds?.length && setRobots(r))
      .catch(() => {});
    getJson<RunState>("/api/runs/current")
      .then((s) => {
        setState(s);
        if (s.status !== "none") watch();
      })
      .catch(() => {});
  }, [refreshFiles, watch]);

  const xml = files.filter((f) => f.endsWith(".xml"));
  useEffect(() => {
    if (!program && xml.length) setProgram(xml[0]);
  }, [xml, program]);
  useEffect(() => {
    if (!program) return;
    readFile(program)
      .then((text) => setShape(parseProgram(text)))
      .catch(() => setShape(null));
  }, [program]);

  const folded = useMemo(() => fold(events), [events]);
  const status = state?.status ?? "none";
  const running = status === "running";

  const start = async () => {
    setError("");
    setNote("");
    const [which, name] = robot.split(":");
    try {
      const body = {
        program,
        database: database || null,
        world: which === "world" ? name : null,
        task: which === "task" ? name : null,
        seed,
      };
      const answer = await postJson<RunState>("/api/runs", body);
      setEvents([]);
      setState(answer);
      readFile(program)
        .then((text) => setShape(parseProgram(text)))
        .catch(() => {});
      watch();
    } catch (e) {
      setError(e instanceof Error ? e.message : String(e));
    }
  };

  const stop = async () => {
    try {
      setState(await postJson<RunState>("/api/runs/current/stop"));
    } catch (e) {
      setError(e instanceof Error ? e.message : String(e));
    }
  };

  const feedback = async (kind: "reward" | "penalty") => {
    setNote("");
    try {
      const answer = await postJson<{ behavior: string; cost: number; saved: boolean }>(
        "/api/runs/current/feedback",
        { behavior: behavior || folded.behaviors[0], [kind]: 1 },
      );
      setNote(
        `${kind === "reward" ? "Rewarded" : "Penalised"} ${answer.behavior}: its cost is now ` +
          `${answer.cost.toPrecision(3)}${answer.saved ? " (saved in the database)" : ""}`,
      );
    } catch (e) {
      setNote(e instanceof Error ? e.message : String(e));
    }
  };

  const request = status === "paused" ? (state?.request ?? null) : null;

  return (
    <div className="run-page">
      <section className="run-controls panel" aria-label="run controls">
        <label>
          Program{" "}
          <select aria-label="program" value={program} onChange={(e) => setProgram(e.target.value)}>
            {xml.map((f) => (
              <option key={f}>{f}</option>
            ))}
          </select>
        </label>
        <label>
          Database{" "}
          <select aria-label="database" value={database} onChange={(e) => setDatabase(e.target.value)}>
            <option value="">(none)</option>
            {xml.map((f) => (
              <option key={f}>{f}</option>
            ))}
          </select>
        </label>
        <label>
          Robot{" "}
          <select aria-label="robot" value={robot} onChange={(e) => setRobot(e.target.value)}>
            <optgroup label="mobile robot in world">
              {robots.worlds.map((w) => (
                <option key={w} value={`world:${w}`}>
                  mobile robot: {w}
                </option>
              ))}
            </optgroup>
            <optgroup label="manipulator at task">
              {robots.tasks.map((t) => (
                <option key={t} value={`task:${t}`}>
                  manipulator: {t}
                </option>
              ))}
            </optgroup>
          </select>
        </label>
        <label>
          Seed{" "}
          <input
            aria-label="seed"
            type="number"
            min={0}
            value={seed}
            onChange={(e) => setSeed(Math.max(0, Number(e.target.value) || 0))}
          />
        </label>
        <button className="primary" disabled={running || !program} onClick={start}>
          Start
        </button>
        <button disabled={status === "none"} onClick={stop}>
          Stop
        </button>
        <span className={`run-status status-${status}`} aria-label="run status">
          {status}
        </span>
        {error && <span className="error">{error}</span>}
        {state?.error && <span className="error">{state.error}</span>}
      </section>

      {request && (
        <Teach
          request={request}
          state={state as RunState}
          files={files.filter((f) => !f.endsWith(".xml"))}
          height={height}
          onHeight={setHeight}
          onChange={setState}
          onResumed={watch}
        />
      )}

      <div className="run-main">
        <RunGraph shape={shape} folded={folded} />
        <Camera
          active={running || Boolean(state?.teaching)}
          onDrag={
            state?.teaching?.kind === "drag-arm"
              ? (u, v) => {
                  postJson("/api/runs/current/teach/target", { u, v, height }).catch(() => {});
                }
              : undefined
          }
        />
      </div>

      <section className="run-feedback panel" aria-label="feedback">
        <h3>Feedback</h3>
        <p className="muted">
          Reward or penalise a behavior the run chose: its cost halves or doubles, so the planner
          prefers or avoids it next time.
        </p>
        <select
          aria-label="behavior"
          value={behavior || folded.behaviors[0] || ""}
          onChange={(e) => setBehavior(e.target.value)}
        >
          {folded.behaviors.length === 0 && <option value="">no behavior yet</option>}
          {folded.behaviors.map((b) => (
            <option key={b}>{b}</option>
          ))}
        </select>{" "}
        <button disabled={!folded.behaviors.length} onClick={() => feedback("reward")}>
          Reward
        </button>{" "}
        <button disabled={!folded.behaviors.length} onClick={() => feedback("penalty")}>
          Penalty
        </button>
        {note && <p className="run-note">{note}</p>}
      </section>

      <section className="run-log panel" aria-label="event log">
        <h3>Events ({events.length})</h3>
        <pre>{events.map(describe).join("\n")}</pre>
      </section>
    </div>
  );
}
