// A paused run's training request in plain words, and the controls to give the demonstration on
// the paused robot, from where the program left it:
//   drive         hold the arrow keys (or the on-screen ones) to drive; Finish where it should go
//   drag-arm      press and drag on the camera picture where the gripper should go (the height
//                 slider raises the level); open or close the gripper; Finish
//   point-camera  press the arrow keys to turn the head one step a press; Finish
//   show-object   lift the object away and capture the background, then put it back and capture
//   show-image / show-view   capture the view
// Finish (or the last capture) trains the node from the recording and the run goes on. Any kind
// can also be trained from a workspace file made on a Teach page.
import { useEffect, useRef, useState } from "react";
import { postJson } from "../api";
import type { RunState, TrainingRequest } from "./events";

const STEPPED = ["drive", "drag-arm", "point-camera"];
const CAPTURED = ["show-object", "show-image", "show-view"];
const SPEED = 0.4; // [m/s] the up/down keys (drive)
const TURN = 0.8; // [rad/s] the left/right keys (drive)
const KEYS = ["ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight"];
const HEAD: Record<string, string> = {
  ArrowUp: "up",
  ArrowDown: "down",
  ArrowLeft: "left",
  ArrowRight: "right",
};

function twist(held: Set<string>): { v: number; omega: number } {
  const v = (held.has("ArrowUp") ? SPEED : 0) - (held.has("ArrowDown") ? SPEED : 0);
  const omega = (held.has("ArrowLeft") ? TURN : 0) - (held.has("ArrowRight") ? TURN : 0);
  return { v, omega };
}

const KIND_WORDS: Record<string, string> = {
  drive: "drive the robot to the place",
  "drag-arm": "drag the arm",
  "show-object": "show the object",
  "show-background": "show the background",
  "point-camera": "point the camera",
  "show-image": "show the scene",
  "show-view": "show the hand camera's view",
};

type Answer = RunState & { demonstration?: string; objects?: string[] };

export function Teach(props: {
  request: TrainingRequest;
  state: RunState;
  files: string[];
  height: number;
  onHeight: (height: number) => void;
  onChange: (state: RunState) => void;
  onResumed: () => void;
}) {
  const { request, state, files, height, onHeight, onChange, onResumed } = props;
  const teaching = state.teaching ?? null;
  const [error, setError] = useState("");
  const [busy, setBusy] = useState(false);
  const [file, setFile] = useState("");
  const [held, setHeld] = useState<string[]>([]);
  const [objects, setObjects] = useState<string[]>([]);
  const [object, setObject] = useState("");
  const [captured, setCaptured] = useState(false);
  const keys = useRef(new Set<string>());
  const live = STEPPED.includes(request.kind) || CAPTURED.includes(request.kind);
  const kind = teaching?.kind ?? request.kind;

  const call = async (path: string, body: unknown = {}) => {
    setBusy(true);
    setError("");
    try {
      const answer = await postJson<Answer>(path, body);
      if ("status" in answer) onChange(answer);
      if (answer.status === "running" || answer.status === "succeeded") onResumed();
      return answer;
    } catch (e) {
      setError(e instanceof Error ? e.message : String(e));
      return null;
    } finally {
      setBusy(false);
    }
  };

  const begin = async () => {
    setCaptured(false);
    const answer = await call("/api/runs/current/teach/start");
    if (answer?.objects) {
      setObjects(answer.objects);
      setObject(answer.objects[0] ?? "");
    }
  };

  // drive: the held arrow keys, sent on each change and every 200 ms while one is held;
  // point-camera: each press (and each key repeat) turns the head one step
  useEffect(() => {
    if (!teaching || (kind !== "drive" && kind !== "point-camera")) return;
    const send = () =>
      postJson("/api/runs/current/teach/drive", twist(keys.current)).catch(() => {});
    const down = (e: KeyboardEvent) => {
      if (!KEYS.includes(e.key)) return;
      e.preventDefault();
      if (kind === "point-camera") {
        postJson("/api/runs/current/teach/key", { key: HEAD[e.key] }).catch(() => {});
        setHeld([e.key]);
        return;
      }
      if (!keys.current.has(e.key)) {
        keys.current.add(e.key);
        setHeld([...keys.current]);
        send();
      }
    };
    const up = (e: KeyboardEvent) => {
      if (!KEYS.includes(e.key)) return;
      e.preventDefault();
      keys.current.delete(e.key);
      setHeld([...keys.current]);
      if (kind === "drive") send();
    };
    const blur = () => {
      keys.current.clear();
      setHeld([]);
      if (kind === "drive") send();
    };
    const timer = window.setInterval(() => {
      if (kind === "drive" && keys.current.size) send();
    }, 200);
    window.addEventListener("keydown", down);
    window.addEventListener("keyup", up);
    window.addEventListener("blur", blur);
    return () => {
      window.clearInterval(timer);
      window.removeEventListener("keydown", down);
      window.removeEventListener("keyup", up);
      window.removeEventListener("blur", blur);
      keys.current.clear();
    };
  }, [teaching, kind]);

  const pad = (key: string, text: string) => (
    <button
      type="button"
      className={held.includes(key) ? "key held" : "key"}
      aria-label={key}
      onPointerDown={() => window.dispatchEvent(new KeyboardEvent("keydown", { key }))}
      onPointerUp={() => window.dispatchEvent(new KeyboardEvent("keyup", { key }))}
      onPointerLeave={() =>
        keys.current.has(key) && window.dispatchEvent(new KeyboardEvent("keyup", { key }))
      }
    >
      {text}
    </button>
  );
  const keypad = (
    <div className="keypad">
      <span />
      {pad("ArrowUp", "↑")}
      <span />
      {pad("ArrowLeft", "←")}
      {pad("ArrowDown", "↓")}
      {pad("ArrowRight", "→")}
    </div>
  );
  const finish = (
    <>
      <button
        className="primary"
        disabled={busy}
        onClick={() => call("/api/runs/current/teach/finish")}
      >
        Finish
      </button>{" "}
    </>
  );
  const cancel = (
    <button disabled={busy} onClick={() => call("/api/runs/current/teach/cancel")}>
      Cancel
    </button>
  );

  return (
    <section className="run-teach panel" aria-label="training request">
      <h3>The run is waiting for a demonstration</h3>
      <p className="run-request">
        Node <code>{request.node}</code> ({request.primitive}) needs you to{" "}
        <strong>{KIND_WORDS[request.kind] ?? request.kind}</strong> (<code>{request.kind}</code>
        , on the {request.robot} robot): <q>{request.prompt}</q>.
      </p>
      {live && !teaching && (
        <button className="primary" disabled={busy} onClick={begin}>
          Start demonstration
        </button>
      )}
      {teaching && (
        <div className="run-live" aria-label="live demonstration">
          {kind === "drive" && (
            <>
              <p>
                Recording: hold the arrow keys to drive the robot (↑ forward, ↓ back, ← → turn),
                then press Finish where it should go. <span className="muted">{held.join(" ")}</span>
              </p>
              {keypad}
              {finish}
              {cancel}
            </>
          )}
          {kind === "point-camera" && (
            <>
              <p>
                Press the arrow keys to turn the camera, one step a press, until it looks where it
                should; then Finish.
              </p>
              {keypad}
              {finish}
              {cancel}
            </>
          )}
          {kind === "drag-arm" && (
            <>
              <p>
                Press and drag on the camera picture where the gripper should go: the hand pulls
                it there on the level it started at, raised by the height below. Then Finish.
              </p>
              <label>
                Height{" "}
                <input
                  type="range"
                  aria-label="height"
                  min={-0.2}
                  max={0.2}
                  step={0.01}
                  value={height}
                  onChange={(e) => onHeight(Number(e.target.value))}
                />{" "}
                {(height * 100).toFixed(0)} cm
              </label>{" "}
              <button onClick={() => call("/api/runs/current/teach/target", { gripper: 0 })}>
                Close gripper
              </button>{" "}
              <button onClick={() => call("/api/runs/current/teach/target", { gripper: 1 })}>
                Open gripper
              </button>
              <p>{finish}{cancel}</p>
            </>
          )}
          {kind === "show-object" && (
            <>
              <p>
                First lift the object away and capture the background; then put it back and
                capture again: the robot learns it from the difference.
              </p>
              <label>
                Object{" "}
                <select
                  aria-label="object"
                  value={object}
                  disabled={captured}
                  onChange={(e) => setObject(e.target.value)}
                >
                  {objects.map((o) => (
                    <option key={o}>{o}</option>
                  ))}
                </select>
              </label>{" "}
              <button
                disabled={busy || captured}
                onClick={async () => {
                  const answer = await call("/api/runs/current/teach/capture", {
                    what: "background",
                    object,
                  });
                  if (answer) setCaptured(true);
                }}
              >
                Lift it away and capture the background
              </button>{" "}
              <button
                className="primary"
                disabled={busy || !captured}
                onClick={() => call("/api/runs/current/teach/capture", { what: "object" })}
              >
                Put it back and capture the object
              </button>{" "}
              {cancel}
            </>
          )}
          {(kind === "show-image" || kind === "show-view") && (
            <>
              <p>
                Set the scene as it should be remembered, then capture the{" "}
                {kind === "show-view" ? "hand" : "head"} camera's view.
              </p>
              <button
                className="primary"
                disabled={busy}
                onClick={() => call("/api/runs/current/teach/capture", { what: "view" })}
              >
                Capture the view
              </button>{" "}
              {cancel}
            </>
          )}
        </div>
      )}
      {!teaching && (
        <div className="run-from-file">
          {live ? "Or train" : "Train"} it from a workspace file (made on a Teach page):{" "}
          <select
            aria-label="demonstration file"
            value={file}
            onChange={(e) => setFile(e.target.value)}
          >
            <option value="">choose a file</option>
            {files.map((f) => (
              <option key={f} value={f}>
                {f}
              </option>
            ))}
          </select>{" "}
          <button
            disabled={busy || !file}
            onClick={() =>
              call("/api/runs/current/train", { node: request.node, demonstration: file })
            }
          >
            Train
          </button>
        </div>
      )}
      {error && <p className="error">{error}</p>}
    </section>
  );
}
