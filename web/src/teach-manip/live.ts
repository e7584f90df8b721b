// The live manipulator over the WebSocket /ws/teach/manip: its state (JSON, about 20 a second,
// with the wrist wrench samples since the last one), the head and hand camera frames (binary:
// byte 0 is the camera, 0 head, 1 hand, the rest a JPEG), and the person's input going back.
import { useCallback, useEffect, useRef, useState } from "react";
import { socket } from "../api";

export interface Take {
  rows: number;
  seconds: number;
  labels: string[];
  saved_as: string | null;
}

export interface LiveState {
  t: number;
  task: string;
  seed: number;
  label: string;
  fused: boolean;
  gripper: "open" | "closed";
  grasped: string | null;
  recording: boolean;
  rows: number;
  operator: number[];
  ee: number[];
  door_angle: number | null;
  wiped: number | null;
  frames: number;
  take: Take | null;
}

/** One wrench sample: t [s], fx, fy, fz [N], tx, ty, tz [N m] (tool frame). */
export type WrenchSample = number[];

export interface Input {
  keys?: string[];
  axes?: number[];
  label?: string;
  gripper?: boolean;
  fused?: boolean;
}

export const CAMERAS = ["head", "hand"] as const;
const PLOT_SECONDS = 5;

export function useLive(enabled: boolean) {
  const [state, setState] = useState<LiveState | null>(null);
  const [frames, setFrames] = useState<Record<string, string>>({});
  const [connected, setConnected] = useState(false);
  const [error, setError] = useState("");
  const wrench = useRef<WrenchSample[]>([]);
  const [wrenchTick, setWrenchTick] = useState(0);
  const ws = useRef<WebSocket | null>(null);

  useEffect(() => {
    if (!enabled) return;
    let closed = false;
    let retry: number | undefined;
    const urls: Record<string, string> = {};
    const open = () => {
      const s = socket("/ws/teach/manip");
      s.binaryType = "arraybuffer";
      ws.current = s;
      s.onopen = () => setConnected(true);
      s.onmessage = (event) => {
        if (typeof event.data === "string") {
          const message = JSON.parse(event.data);
          if (message.type === "error") {
            setError(message.detail);
            return;
          }
          const samples: WrenchSample[] = message.wrench ?? [];
          if (samples.length) {
            const all = wrench.current.concat(samples);
            const last = all[all.length - 1][0];
            // a new take starts at t = 0: drop what is "in the future" of it
            const kept = all.filter((w) => w[0] > last - PLOT_SECONDS && w[0] <= last);
            wrench.current = kept;
            setWrenchTick((n) => n + 1);
          }
          setState(message as LiveState);
          return;
        }
        const bytes = new Uint8Array(event.data as ArrayBuffer);
        const camera = CAMERAS[bytes[0]] ?? "head";
        const url = URL.createObjectURL(new Blob([bytes.slice(1)], { type: "image/jpeg" }));
        if (urls[camera]) URL.revokeObjectURL(urls[camera]);
        urls[camera] = url;
        setFrames((f) => ({ ...f, [camera]: url }));
      };
      s.onclose = () => {
        setConnected(false);
        if (!closed) retry = window.setTimeout(open, 1000);
      };
    };
    open();
    return () => {
      closed = true;
      window.clearTimeout(retry);
      ws.current?.close();
      ws.current = null;
    };
  }, [enabled]);

  /** Send the person's input; false when the socket is not open (nothing was sent). */
  const send = useCallback((input: Input): boolean => {
    const s = ws.current;
    if (!s || s.readyState !== WebSocket.OPEN) return false;
    s.send(JSON.stringify(input));
    return true;
  }, []);
  return { state, frames, connected, error, wrench: wrench.current, wrenchTick, send };
}
