// Teach (mobile robot): drive the robot live in a 2D world (arrow keys or a gamepad), record a
// demonstration and name it, learn fusion weights per context from chosen demonstrations, see
// the weights and the particle posterior, and run the learned policy in another world.
// The server side is src/repertoire/web/teach_mobile.py; frames arrive over /ws/teach/mobile.
import { useCallback, useEffect, useRef, useState } from "react";
import { getJson, postJson, socket } from "../api";
import { useDrive } from "../teach-mobile/drive";
import { Posterior } from "../teach-mobile/Posterior";
import {
  colorOf,
  type DemoRow,
  type Frame,
  type LearnState,
  type SessionState,
  type WorldInfo,
  type WorldRow,
} from "../teach-mobile/types";
import { WorldCanvas } from "../teach-mobile/WorldCanvas";
import "../teach-mobile/teach-mobile.css";

const API = "/api/teach/mobile";
const DEFAULT_WORLD = "two-corridors";

function message(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

function fileUrl(name: string): string {
  return `/api/files/${encodeURI(name)}`;
}

function stem(name: string): string {
  return name.replace(/^.*\//, "").replace(/\.(parquet|json)$/, "");
}

export function TeachMobile() {
  const [worlds, setWorlds] = useState<WorldRow[]>([]);
  const [maps, setMaps] = useState<string[]>([]);
  const [world, setWorld] = useState<WorldInfo | null>(null);
  const [mapVersion, setMapVersion] = useState(0);
  const [frame, setFrame] = useState<Frame | null>(null);
  const [state, setState] = useState<SessionState | null>(null);
  const [demos, setDemos] = useState<DemoRow[]>([]);
  const [chosen, setChosen] = useState<string[]>([]);
  const [demoName, setDemoName] = useState("");
  const [policyName, setPolicyName] = useState("");
  const [particles, setParticles] = useState(200);
  const [learn, setLearn] = useState<LearnState | null>(null);
  const [policies, setPolicies] = useState<string[]>([]);
  const [runPolicy, setRunPolicy] = useState("");
  const [runWorld, setRunWorld] = useState("t-junction");
  const [runSteps, setRunSteps] = useState(300);
  const [error, setError] = useState<string | null>(null);
  const [connected, setConnected] = useState(false);
  const ws = useRef<WebSocket | null>(null);
  const worldId = useRef<string | null>(null);
  const lastMode = useRef<string | null>(null);

  const refreshLists = useCallback(async () => {
    const [d, p] = await Promise.all([
      getJson<{ demonstrations: DemoRow[] }>(`${API}/demos`),
      getJson<{ policies: string[] }>(`${API}/policies`),
    ]);
    setDemos(d.demonstrations);
    setPolicies(p.policies);
    setRunPolicy((current) => current || p.policies[p.policies.length - 1] || "");
  }, []);

  const refreshState = useCallback(async () => {
    setState(await getJson<SessionState>(`${API}/state`));
  }, []);

  const showWorld = useCallback((info: WorldInfo) => {
    worldId.current = info.world;
    setWorld(info);
    setMapVersion((v) => v + 1);
  }, []);

  const act = useCallback(async (call: () => Promise<void>) => {
    setError(null);
    try {
      await call();
    } catch (e) {
      setError(message(e));
    }
  }, []);

  // first load: the worlds, the session (a world open already, or the default), the lists
  useEffect(() => {
    act(async () => {
      const listed = await getJson<{ worlds: WorldRow[]; maps: string[] }>(`${API}/worlds`);
      setWorlds(listed.worlds);
      setMaps(listed.maps);
      const now = await getJson<SessionState>(`${API}/state`);
      setState(now);
      if (now.world) showWorld(await getJson<WorldInfo>(`${API}/world`));
      else showWorld(await postJson<WorldInfo>(`${API}/world`, { world: DEFAULT_WORLD }));
      await refreshLists();
      const learning = await getJson<LearnState>(`${API}/learn`);
      if (learning.status !== "idle") setLearn(learning);
    });
  }, [act, refreshLists, showWorld]);

  // the live stream, reconnecting if it drops
  useEffect(() => {
    let closed = false;
    let retry = 0;
    const connect = () => {
      const live = socket("/ws/teach/mobile");
      ws.current = live;
      live.onopen = () => setConnected(true);
      live.onclose = () => {
        setConnected(false);
        if (!closed) retry = window.setTimeout(connect, 1000);
      };
      live.onmessage = (event) => {
        const data = JSON.parse(event.data);
        if (data.type === "frame") {
          const f = data as Frame;
          setFrame(f);
          if (f.world !== worldId.current) {
            worldId.current = f.world;
            getJson<WorldInfo>(`${API}/world`).then(showWorld, () => undefined);
          }
          if (f.mode !== lastMode.current) {
            lastMode.current = f.mode;
            refreshState().catch(() => undefined);
            refreshLists().catch(() => undefined);
          }
        } else if (data.type === "state") {
          setState(data as SessionState);
        } else if (data.type === "error") {
          setError(data.detail);
        }
      };
    };
    connect();
    return () => {
      closed = true;
      window.clearTimeout(retry);
      ws.current?.close();
    };
  }, [refreshLists, refreshState, showWorld]);

  const send = useCallback((forward: number, turn: number) => {
    const live = ws.current;
    if (live && live.readyState === WebSocket.OPEN) {
      live.send(JSON.stringify({ type: "drive", forward, turn }));
    } else {
      postJson(`${API}/command`, { forward, turn }).catch((e) => setError(message(e)));
    }
  }, []);
  useDrive(send, true);

  // learning: poll its progress until it is over
  useEffect(() => {
    if (learn?.status !== "learning") return;
    const timer = window.setInterval(async () => {
      try {
        const now = await getJson<LearnState>(`${API}/learn`);
        setLearn(now);
        if (now.status !== "learning") {
          await refreshLists();
          if (now.policy) setRunPolicy(now.policy);
        }
      } catch (e) {
        setError(message(e));
      }
    }, 250);
    return () => window.clearInterval(timer);
  }, [learn?.status, refreshLists]);

  const mode = frame?.mode ?? state?.mode ?? "idle";
  const rows = frame?.rows ?? state?.rows ?? 0;
  const busy = mode === "recording" || mode === "running";

  const pickWorld = (id: string) =>
    act(async () => showWorld(await postJson<WorldInfo>(`${API}/world`, { world: id })));
  const record = () =>
    act(async () => {
      setState(await postJson<SessionState>(`${API}/record`));
      lastMode.current = "recording";
    });
  const stop = () =>
    act(async () => {
      const now = await postJson<SessionState>(`${API}/stop`);
      setState(now);
      if (now.pending && !demoName) setDemoName(`drive-${new Date().toISOString().slice(11, 19).replace(/:/g, "")}`);
    });
  const save = () =>
    act(async () => {
      const saved = await postJson<{ saved: string; rows: number }>(`${API}/save`, { name: demoName });
      await refreshLists();
      await refreshState();
      setChosen((c) => (c.includes(saved.saved) ? c : [...c, saved.saved]));
      if (!policyName) setPolicyName(stem(saved.saved));
    });
  const startLearning = () =>
    act(async () => {
      setLearn(
        await postJson<LearnState>(`${API}/learn`, {
          demonstrations: chosen,
          name: policyName || "policy",
          n_particles: particles,
        }),
      );
    });
  const run = () =>
    act(async () => {
      showWorld(
        await postJson<WorldInfo>(`${API}/run`, { policy: runPolicy, world: runWorld, steps: runSteps }),
      );
      lastMode.current = "running";
    });

  const status =
    mode === "recording"
      ? `Recording: ${rows} rows`
      : mode === "running"
        ? `Running a policy: ${rows} steps`
        : mode === "driving"
          ? "Driving (not recording)"
          : "Idle";
  const result = learn?.result ?? null;

  return (
    <div className="tm">
      <h1>Teach (mobile robot)</h1>
      <div className="tm-layout">
        <section className="tm-view" aria-label="world view">
          <div className="tm-toolbar">
            <label>
              World{" "}
              <select
                aria-label="World"
                value={world?.world ?? ""}
                disabled={busy}
                onChange={(e) => pickWorld(e.target.value)}
              >
                {!world && <option value="">…</option>}
                {worlds.map((w) => (
                  <option key={w.name} value={w.name} title={w.description}>
                    {w.name} ({w.size})
                  </option>
                ))}
                {maps.map((m) => (
                  <option key={m} value={m}>
                    {m}
                  </option>
                ))}
              </select>
            </label>
            <span className={`tm-mode tm-mode-${mode}`} role="status" aria-label="robot status" data-mode={mode}>
              {status}
            </span>
            <span className="tm-muted">{connected ? "live" : "connecting…"}</span>
          </div>
          <WorldCanvas
            world={world}
            frame={frame}
            mapUrl={world ? `${API}/map.png?w=${encodeURIComponent(world.world)}&v=${mapVersion}` : null}
          />
          <p className="tm-muted">
            Hold the arrow keys to drive (key up stops), or use a gamepad's left stick.
            {frame && (
              <>
                {" "}
                t = {frame.t.toFixed(1)} s · v = {frame.velocity[0].toFixed(2)} m/s · ω ={" "}
                {frame.velocity[1].toFixed(2)} rad/s{frame.collision ? " · collision!" : ""}
              </>
            )}
          </p>
          <ul className="tm-legend" aria-label="votes">
            {(frame?.votes ?? []).map((v) => (
              <li key={v.name} className={v.active ? "" : "tm-off"}>
                <span className="tm-swatch" style={{ background: colorOf(v.name) }} />
                {v.name}
              </li>
            ))}
          </ul>
          {world && <p className="tm-muted">{world.description}</p>}
        </section>

        <aside className="tm-side">
          {error && (
            <p className="error" role="alert">
              {error}
            </p>
          )}
          {state?.notice && <p className="tm-notice">{state.notice}</p>}

          <section className="panel" aria-label="record">
            <h2>Record</h2>
            <div className="tm-row">
              <button className="primary" onClick={record} disabled={busy || !world}>
                Record
              </button>
              <button onClick={stop} disabled={!busy}>
                Stop
              </button>
            </div>
            {state?.pending && (
              <div className="tm-row">
                <label>
                  Demonstration name{" "}
                  <input value={demoName} onChange={(e) => setDemoName(e.target.value)} size={16} />
                </label>
                <button onClick={save} disabled={!demoName}>
                  Save
                </button>
                <span className="tm-muted">{state.pending.rows} rows</span>
              </div>
            )}
          </section>

          <section className="panel" aria-label="demonstrations">
            <h2>Demonstrations</h2>
            {demos.length === 0 && <p className="tm-muted">none yet: record one</p>}
            <ul className="tm-list">
              {demos.map((d) => (
                <li key={d.name}>
                  <label>
                    <input
                      type="checkbox"
                      checked={chosen.includes(d.name)}
                      onChange={(e) =>
                        setChosen((c) => (e.target.checked ? [...c, d.name] : c.filter((n) => n !== d.name)))
                      }
                    />{" "}
                    {d.name}
                  </label>{" "}
                  <span className="tm-muted">
                    {d.rows} rows · {d.world}
                  </span>{" "}
                  <a href={fileUrl(d.name)} download={d.name.replace(/^.*\//, "")}>
                    Parquet
                  </a>
                </li>
              ))}
            </ul>
          </section>

          <section className="panel" aria-label="learn">
            <h2>Learn fusion</h2>
            <div className="tm-row">
              <label>
                Policy name{" "}
                <input value={policyName} onChange={(e) => setPolicyName(e.target.value)} size={14} />
              </label>
              <label>
                Particles{" "}
                <input
                  type="number"
                  min={1}
                  max={20000}
                  value={particles}
                  onChange={(e) => setParticles(Number(e.target.value))}
                  style={{ width: "6em" }}
                />
              </label>
            </div>
            <div className="tm-row">
              <button
                className="primary"
                onClick={startLearning}
                disabled={!chosen.length || learn?.status === "learning"}
              >
                Learn fusion
              </button>
              <progress
                aria-label="Learning progress"
                max={1}
                value={learn?.fraction ?? 0}
                className="tm-progress"
              />
              <span className="tm-muted">{learn ? `${Math.round(learn.fraction * 100)} % · ${learn.status}` : ""}</span>
            </div>
            {learn?.error && <p className="error">{learn.error}</p>}
            {learn?.warnings.map((w) => (
              <p key={w} className="tm-warning">
                {w}
              </p>
            ))}
            {learn?.status === "done" && learn.policy && (
              <p>
                Policy <a href={fileUrl(learn.policy)} download={learn.policy.replace(/^.*\//, "")}>{learn.policy}</a>{" "}
                <span className="tm-muted">
                  agreement{" "}
                  {Object.entries(result?.agreement ?? {})
                    .map(([k, v]) => `${k} ${v.toFixed(3)}`)
                    .join(", ")}
                </span>
              </p>
            )}
          </section>

          <section className="panel" aria-label="run">
            <h2>Run a policy</h2>
            <div className="tm-row">
              <label>
                Policy{" "}
                <select aria-label="Policy" value={runPolicy} onChange={(e) => setRunPolicy(e.target.value)}>
                  {!policies.length && <option value="">none yet</option>}
                  {policies.map((p) => (
                    <option key={p} value={p}>
                      {p}
                    </option>
                  ))}
                </select>
              </label>
              <label>
                in{" "}
                <select aria-label="Run in world" value={runWorld} onChange={(e) => setRunWorld(e.target.value)}>
                  {worlds.map((w) => (
                    <option key={w.name} value={w.name}>
                      {w.name}
                    </option>
                  ))}
                  {maps.map((m) => (
                    <option key={m} value={m}>
                      {m}
                    </option>
                  ))}
                </select>
              </label>
              <label>
                Steps{" "}
                <input
                  type="number"
                  min={1}
                  max={6000}
                  value={runSteps}
                  onChange={(e) => setRunSteps(Number(e.target.value))}
                  style={{ width: "5em" }}
                />
              </label>
            </div>
            <div className="tm-row">
              <button className="primary" onClick={run} disabled={busy || !runPolicy}>
                Run policy
              </button>
              <button onClick={stop} disabled={mode !== "running"}>
                Stop run
              </button>
            </div>
            {state?.last_run && (
              <p className="tm-muted" aria-label="last run">
                {state.last_run.policy} in {state.last_run.world}: {state.last_run.steps} steps,{" "}
                {state.last_run.path_length_m} m, {state.last_run.collisions} collisions,{" "}
                {state.last_run.reached_goal ? "reached the goal" : "no goal reached"}
              </p>
            )}
          </section>
        </aside>
      </div>

      {result && (
        <section className="panel tm-results" aria-label="learned fusion">
          <table className="figures tm-weights">
            <caption>Learned weights per context</caption>
            <thead>
              <tr>
                <th scope="col">context</th>
                <th scope="col">records</th>
                {result.primitives.map((p) => (
                  <th scope="col" key={p} style={{ color: colorOf(p) }}>
                    {p}
                  </th>
                ))}
              </tr>
            </thead>
            <tbody>
              {result.weights.map((c) => (
                <tr key={c.id} title={c.context}>
                  <th scope="row">
                    {c.id}
                    {c.uses_default ? " (default)" : ""}
                  </th>
                  <td>{c.samples}</td>
                  {result.primitives.map((p) => (
                    <td key={p}>
                      {p in c.weights ? (
                        <span title={`± ${c.spread[p]?.toFixed(3)}`}>{c.weights[p].toFixed(2)}</span>
                      ) : (
                        <span className="tm-muted">·</span>
                      )}
                    </td>
                  ))}
                </tr>
              ))}
            </tbody>
          </table>
          <p className="tm-muted">
            A row per precondition context (its active primitives); weights are on a mean-one scale
            within the context, ± the posterior spread on hover; "(default)" rows had too few
            records and drive with the default weights.
          </p>
          <h2>Particle posterior</h2>
          <Posterior contexts={result.posterior} />
          <ul className="tm-legend">
            {result.primitives.map((p) => (
              <li key={p}>
                <span className="tm-swatch" style={{ background: colorOf(p) }} />
                {p}
              </li>
            ))}
          </ul>
        </section>
      )}
    </div>
  );
}
