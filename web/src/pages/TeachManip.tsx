// Teach (manipulator): drive the mobile manipulator's tool with the keyboard twist mapping or a
// gamepad while watching its head and hand cameras and the wrist wrench; say which behavior is
// being demonstrated (the label); record, stop and name the demonstration; learn a recogniser
// from chosen demonstrations; recognise one and see the behavior diagram and the Fig. 3 plot.
import { useCallback, useEffect, useRef, useState } from "react";
import { ApiError, getJson, postJson } from "../api";
import { CAMERAS, useLive } from "../teach-manip/live";
import { WrenchPlot } from "../teach-manip/WrenchPlot";
import { DiagramView, type Recognition } from "../teach-manip/Diagram";
import "../teach-manip/teach-manip.css";

interface Setup {
  tasks: { name: string; sequence: string[]; behaviors: string[] }[];
  keys: { key: string; axis: string; sign: number }[];
  buttons: Record<string, string>;
  gamepad: Record<string, string>;
  speeds: { linear: number; angular: number };
}

interface Demo {
  name: string;
  task: string;
  rows: number;
  seconds: number;
  labels: string[];
  teacher: string | null;
}

interface Job {
  status: string;
  done?: number;
  total?: number;
  stage?: string;
  error?: string;
  model?: string;
  summary?: { labels: string[]; cv_score: number | null; features: string[]; svm: string } | null;
}

const AXIS_OF_BUTTON: [number, number, number][] = [
  [12, 3, 1], // d-pad up: +wx
  [13, 3, -1],
  [14, 4, 1], // d-pad left: +wy
  [15, 4, -1],
];

function message(err: unknown): string {
  return err instanceof ApiError || err instanceof Error ? err.message : String(err);
}

function typing(target: EventTarget | null): boolean {
  const el = target as HTMLElement | null;
  return !!el && (el.tagName === "INPUT" || el.tagName === "SELECT" || el.tagName === "TEXTAREA");
}

export function TeachManip() {
  const [setup, setSetup] = useState<Setup | null>(null);
  const [ready, setReady] = useState(false);
  const [problem, setProblem] = useState("");
  const live = useLive(ready);
  const state = live.state;
  const task = setup?.tasks.find((t) => t.name === (state?.task ?? "door"));

  // -- the session ----------------------------------------------------------------------------
  useEffect(() => {
    (async () => {
      try {
        setSetup(await getJson<Setup>("/api/teach/manip/setup"));
        const current = await getJson<{ running?: boolean; task?: string }>("/api/teach/manip/session");
        if (!current.running) await postJson("/api/teach/manip/session", { task: "door", seed: 0 });
        setReady(true);
      } catch (err) {
        setProblem(message(err));
      }
    })();
  }, []);

  const changeTask = async (name: string) => {
    try {
      await postJson("/api/teach/manip/session", { task: name, seed: 0 });
      setProblem("");
    } catch (err) {
      setProblem(message(err));
    }
  };

  // -- driving: keys and gamepad --------------------------------------------------------------
  const { send } = live;
  const held = useRef<Set<string>>(new Set());
  useEffect(() => {
    if (!setup) return;
    const mapped = new Set([...setup.keys.map((k) => k.key), " ", "1", "2", "3", "4", "5", "6"]);
    const key = (e: KeyboardEvent) => (e.key.length === 1 ? e.key.toLowerCase() : e.key);
    const down = (e: KeyboardEvent) => {
      if (typing(e.target) || e.ctrlKey || e.metaKey || e.altKey || !mapped.has(key(e))) return;
      e.preventDefault();
      if (held.current.has(key(e))) return;
      held.current.add(key(e));
      send({ keys: [...held.current] });
    };
    const up = (e: KeyboardEvent) => {
      if (!mapped.has(key(e))) return;
      if (!typing(e.target)) e.preventDefault();
      if (held.current.delete(key(e))) send({ keys: [...held.current] });
    };
    const blur = () => {
      held.current.clear();
      send({ keys: [] });
    };
    window.addEventListener("keydown", down);
    window.addEventListener("keyup", up);
    window.addEventListener("blur", blur);
    return () => {
      window.removeEventListener("keydown", down);
      window.removeEventListener("keyup", up);
      window.removeEventListener("blur", blur);
    };
  }, [setup, send]);

  const [pad, setPad] = useState("");
  const gripperOpen = state?.gripper !== "closed";
  const gripperRef = useRef(gripperOpen);
  gripperRef.current = gripperOpen;
  useEffect(() => {
    if (!setup) return;
    let frame = 0;
    let last = [0, 0, 0, 0, 0, 0];
    let pressedA = false;
    const dead = (v: number) => (Math.abs(v) < 0.1 ? 0 : v);
    const poll = () => {
      frame = requestAnimationFrame(poll);
      const gp = Array.from(navigator.getGamepads?.() ?? []).find((g) => g && g.connected);
      if (!gp) {
        setPad((p) => (p ? "" : p));
        return;
      }
      setPad((p) => (p === gp.id ? p : gp.id));
      const { linear, angular } = setup.speeds;
      const a = (i: number) => dead(gp.axes[i] ?? 0);
      const twist = [-a(1) * linear, -a(0) * linear, -a(3) * linear, 0, 0, -a(2) * angular];
      for (const [button, axis, sign] of AXIS_OF_BUTTON) if (gp.buttons[button]?.pressed) twist[axis] += sign * angular;
      if (twist.some((v, i) => Math.abs(v - last[i]) > 0.002) && send({ axes: twist })) last = twist;
      const a0 = !!gp.buttons[0]?.pressed;
      if (a0 && !pressedA && !send({ gripper: !gripperRef.current })) return; // not yet: again
      pressedA = a0;
    };
    frame = requestAnimationFrame(poll);
    return () => cancelAnimationFrame(frame);
  }, [setup, send]);

  // -- label ---------------------------------------------------------------------------------
  const [freeLabel, setFreeLabel] = useState("");
  const chooseLabel = (label: string) => {
    if (label.trim()) send({ label: label.trim() });
  };

  // -- recording -----------------------------------------------------------------------------
  const [takeName, setTakeName] = useState("");
  const [notice, setNotice] = useState("");
  const [demos, setDemos] = useState<Demo[]>([]);
  const [chosen, setChosen] = useState<Set<string>>(new Set());
  const refreshDemos = useCallback(async () => {
    try {
      setDemos((await getJson<{ demos: Demo[] }>("/api/teach/manip/demos")).demos);
    } catch (err) {
      setProblem(message(err));
    }
  }, []);
  useEffect(() => {
    if (ready) refreshDemos();
  }, [ready, refreshDemos]);

  const act = async (what: () => Promise<unknown>) => {
    try {
      await what();
      setProblem("");
    } catch (err) {
      setProblem(message(err));
    }
  };
  const record = () => act(() => postJson("/api/teach/manip/record"));
  const stop = () =>
    act(async () => {
      await postJson("/api/teach/manip/stop");
      setTakeName((n) => n || `${state?.task ?? "demo"}-${demos.length + 1}`);
    });
  const save = () =>
    act(async () => {
      const saved = await postJson<{ saved: string }>("/api/teach/manip/save", { name: takeName.trim() });
      setNotice(`saved ${saved.saved}`);
      setTakeName("");
      await refreshDemos();
    });
  const discard = () => act(() => postJson("/api/teach/manip/discard"));
  const take = state?.take;
  const unsaved = !!take && !take.saved_as && !state?.recording;

  // -- learning ------------------------------------------------------------------------------
  const [modelName, setModelName] = useState("recognizer");
  const [svm, setSvm] = useState("rbf");
  const [job, setJob] = useState<Job>({ status: "none" });
  const [models, setModels] = useState<string[]>([]);
  const refreshModels = useCallback(async () => {
    const found = (await getJson<{ models: string[] }>("/api/teach/manip/models")).models;
    setModels(found);
  }, []);
  useEffect(() => {
    if (ready) refreshModels().catch((err) => setProblem(message(err)));
  }, [ready, refreshModels]);
  const learn = () =>
    act(async () => {
      setJob(await postJson<Job>("/api/teach/manip/learn", { demonstrations: [...chosen], name: modelName.trim(), svm }));
    });
  useEffect(() => {
    if (job.status !== "learning") return;
    const timer = window.setInterval(async () => {
      try {
        const now = await getJson<Job>("/api/teach/manip/learn");
        setJob(now);
        if (now.status === "done") {
          await refreshModels();
          if (now.model) setModel(now.model);
        }
      } catch (err) {
        setProblem(message(err));
      }
    }, 250);
    return () => window.clearInterval(timer);
  }, [job.status, refreshModels]);

  // -- recognising ---------------------------------------------------------------------------
  const [model, setModel] = useState("");
  const [target, setTarget] = useState("");
  const [result, setResult] = useState<Recognition | null>(null);
  const [busy, setBusy] = useState(false);
  const [stamp, setStamp] = useState(0);
  const recognize = () =>
    act(async () => {
      setBusy(true);
      try {
        setResult(
          await postJson<Recognition>("/api/teach/manip/recognize", {
            model: model || models[0],
            demonstration: target || demos[0]?.name,
          }),
        );
        setStamp(Date.now());
      } finally {
        setBusy(false);
      }
    });

  const toggle = (name: string) =>
    setChosen((c) => {
      const next = new Set(c);
      if (next.has(name)) next.delete(name);
      else next.add(name);
      return next;
    });

  const byAxis = new Map<string, string[]>();
  for (const k of setup?.keys ?? []) byAxis.set(k.axis, [...(byAxis.get(k.axis) ?? []), k.key]);

  return (
    <div className="tm">
      <h1>Teach (manipulator)</h1>
      {problem && (
        <p className="error" role="alert">
          {problem}
        </p>
      )}
      {live.error && <p className="error">{live.error}</p>}
      <div className="tm-top">
        <section className="panel tm-live" aria-label="robot">
          <div className="tm-row">
            <label>
              task{" "}
              <select
                aria-label="task"
                value={state?.task ?? "door"}
                disabled={!!state?.recording}
                onChange={(e) => changeTask(e.target.value)}
              >
                {setup?.tasks.map((t) => (
                  <option key={t.name} value={t.name}>
                    {t.name}
                  </option>
                ))}
              </select>
            </label>
            <span className={live.connected ? "tm-conn on" : "tm-conn"}>{live.connected ? "live" : "connecting"}</span>
            <span aria-label="simulation time">t = {state ? state.t.toFixed(1) : "-"} s</span>
            <span>gripper {state?.gripper ?? "-"}{state?.grasped ? ` (holding ${state.grasped})` : ""}</span>
            {state?.door_angle != null && <span>door {state.door_angle.toFixed(2)} rad</span>}
            {state?.wiped != null && <span>wiped {(100 * state.wiped).toFixed(0)} %</span>}
          </div>
          <div className="tm-cameras">
            {CAMERAS.map((c) => (
              <figure key={c}>
                {live.frames[c] ? (
                  <img alt={`${c} camera`} src={live.frames[c]} width={320} height={240} />
                ) : (
                  <div className="tm-blank">waiting for the {c} camera</div>
                )}
                <figcaption>{c} camera</figcaption>
              </figure>
            ))}
          </div>
          <p className="tm-small" aria-label="operator command">
            command:{" "}
            {["vx", "vy", "vz", "wx", "wy", "wz"].map((axis, i) => (
              <span key={axis}>
                {axis} {(state?.operator[i] ?? 0).toFixed(2)}{" "}
              </span>
            ))}
          </p>
          <WrenchPlot samples={live.wrench} />
        </section>

        <section className="panel tm-controls" aria-label="teaching">
          <h2>Behavior being demonstrated</h2>
          <div className="tm-row">
            <select aria-label="behavior" value={task?.behaviors.includes(state?.label ?? "") ? state?.label : ""} onChange={(e) => chooseLabel(e.target.value)}>
              <option value="" disabled>
                (free text)
              </option>
              {task?.behaviors.map((b, i) => (
                <option key={b} value={b}>
                  {i < 6 ? `${b}` : b}
                </option>
              ))}
            </select>
            <input
              aria-label="free label"
              placeholder="or type a new behavior"
              value={freeLabel}
              maxLength={64}
              onChange={(e) => setFreeLabel(e.target.value)}
              onKeyDown={(e) => {
                if (e.key === "Enter") chooseLabel(freeLabel);
              }}
            />
            <button onClick={() => chooseLabel(freeLabel)} disabled={!freeLabel.trim()}>
              Use
            </button>
          </div>
          <p>
            label now: <strong aria-label="current label">{state?.label ?? "-"}</strong>
          </p>
          <label className="tm-check">
            <input type="checkbox" checked={!!state?.fused} onChange={(e) => send({ fused: e.target.checked })} /> the behavior holds
            its constrained axes (the paper's fusion; the keys drive the free ones)
          </label>

          <h2>Record</h2>
          <div className="tm-row">
            <button className="primary" onClick={record} disabled={!state || state.recording}>
              Record
            </button>
            <button onClick={stop} disabled={!state?.recording}>
              Stop
            </button>
            <span aria-label="recording status">
              {state?.recording
                ? `recording: ${state.rows} rows (${(state.rows / 50).toFixed(1)} s)`
                : take
                  ? `last take: ${take.rows} rows, ${take.seconds} s, ${take.labels.join(" → ")}${take.saved_as ? `, saved as ${take.saved_as}` : ", not saved"}`
                  : "not recording"}
            </span>
          </div>
          {unsaved && (
            <div className="tm-row">
              <input aria-label="demonstration name" value={takeName} onChange={(e) => setTakeName(e.target.value)} placeholder="name" />
              <button className="primary" onClick={save} disabled={!takeName.trim()}>
                Save
              </button>
              <button onClick={discard}>Discard</button>
            </div>
          )}
          {notice && <p className="tm-notice">{notice}</p>}

          <h2>Drive</h2>
          <table className="figures tm-keys" aria-label="keyboard twist mapping">
            <thead>
              <tr>
                <th>axis</th>
                <th>keys (+ / −)</th>
                <th>axis</th>
                <th>keys (+ / −)</th>
              </tr>
            </thead>
            <tbody>
              {[0, 1, 2].map((i) => {
                const lin = ["vx", "vy", "vz"][i];
                const ang = ["wx", "wy", "wz"][i];
                return (
                  <tr key={i}>
                    <td>{lin}</td>
                    <td>{(byAxis.get(lin) ?? []).join(" / ")}</td>
                    <td>{ang}</td>
                    <td>{(byAxis.get(ang) ?? []).join(" / ")}</td>
                  </tr>
                );
              })}
            </tbody>
          </table>
          <p className="tm-small">
            Held keys add up, at {setup?.speeds.linear} m/s and {setup?.speeds.angular} rad/s per key (world frame). Space opens or
            closes the gripper; 1–6 select the behaviors B1–B6.
          </p>
          <details>
            <summary>Gamepad{pad ? `: ${pad}` : " (none connected; press a button on it)"}</summary>
            <ul className="tm-small">
              {Object.entries(setup?.gamepad ?? {}).map(([control, meaning]) => (
                <li key={control}>
                  {control}: {meaning}
                </li>
              ))}
            </ul>
          </details>
          <button onClick={() => send({ gripper: !gripperOpen })}>{gripperOpen ? "Close gripper" : "Open gripper"}</button>
        </section>
      </div>

      <section className="panel tm-learn" aria-label="demonstrations">
        <h2>Demonstrations</h2>
        <table className="figures tm-demos" aria-label="demonstrations">
          <thead>
            <tr>
              <th>learn</th>
              <th>file</th>
              <th>task</th>
              <th>seconds</th>
              <th>behaviors</th>
            </tr>
          </thead>
          <tbody>
            {demos.map((d) => (
              <tr key={d.name}>
                <td>
                  <input type="checkbox" aria-label={`learn from ${d.name}`} checked={chosen.has(d.name)} onChange={() => toggle(d.name)} />
                </td>
                <td className="tm-left">
                  <a href={`/api/files/${d.name}`} download>
                    {d.name}
                  </a>
                </td>
                <td>{d.task}</td>
                <td>{d.seconds.toFixed(1)}</td>
                <td className="tm-left">{d.labels.join(" → ")}</td>
              </tr>
            ))}
            {!demos.length && (
              <tr>
                <td colSpan={5}>none yet: record one above</td>
              </tr>
            )}
          </tbody>
        </table>
        <button onClick={refreshDemos}>Refresh</button>

        <h2>Learn a recogniser</h2>
        <div className="tm-row">
          <label>
            model name <input aria-label="model name" value={modelName} onChange={(e) => setModelName(e.target.value)} />
          </label>
          <label>
            SVM{" "}
            <select aria-label="svm" value={svm} onChange={(e) => setSvm(e.target.value)}>
              <option value="rbf">RBF</option>
              <option value="linear">linear</option>
            </select>
          </label>
          <button className="primary" onClick={learn} disabled={!chosen.size || job.status === "learning" || !modelName.trim()}>
            Learn from {chosen.size} demonstration{chosen.size === 1 ? "" : "s"}
          </button>
          {job.status !== "none" && (
            <>
              <progress aria-label="learning progress" value={job.done ?? 0} max={job.total ?? 1} />
              <span aria-label="learning status">
                {job.status === "learning" ? job.stage : job.status === "done" ? `learned ${job.model}` : `failed: ${job.error}`}
              </span>
            </>
          )}
        </div>
        {job.status === "done" && job.summary && (
          <p className="tm-small" aria-label="learned model">
            behaviors: {job.summary.labels.join(", ")}; cross-validated accuracy{" "}
            {job.summary.cv_score == null ? "-" : `${(100 * job.summary.cv_score).toFixed(1)} %`}; features:{" "}
            {job.summary.features.join(", ")}
          </p>
        )}

        <h2>Recognise a demonstration</h2>
        <div className="tm-row">
          <label>
            model{" "}
            <select aria-label="model" value={model || models[0] || ""} onChange={(e) => setModel(e.target.value)}>
              {models.map((m) => (
                <option key={m}>{m}</option>
              ))}
            </select>
          </label>
          <label>
            demonstration{" "}
            <select aria-label="demonstration to recognise" value={target || demos[0]?.name || ""} onChange={(e) => setTarget(e.target.value)}>
              {demos.map((d) => (
                <option key={d.name}>{d.name}</option>
              ))}
            </select>
          </label>
          <button className="primary" onClick={recognize} disabled={!models.length || !demos.length || busy}>
            {busy ? "Recognising…" : "Recognise"}
          </button>
        </div>
        {result && <DiagramView result={result} stamp={stamp} />}
      </section>
    </div>
  );
}
