// The person's command: held arrow keys (key up stops) or a gamepad's left stick, polled with
// requestAnimationFrame through the Gamepad API. `send(forward, turn)` is called whenever the
// command changes, each axis in [-1, 1] (forward positive, turn positive = to the left).
import { useEffect, useRef } from "react";

const DEADZONE = 0.15; // stick axes below this read 0
const STEP = 0.02; // a stick change smaller than this is not sent again

const KEYS: Record<string, [number, number]> = {
  ArrowUp: [1, 0],
  ArrowDown: [-1, 0],
  ArrowLeft: [0, 1],
  ArrowRight: [0, -1],
};

function typing(target: EventTarget | null): boolean {
  const el = target as HTMLElement | null;
  if (!el || !el.tagName) return false;
  const tag = el.tagName.toLowerCase();
  const kind = (el as HTMLInputElement).type;
  return tag === "textarea" || (tag === "input" && kind !== "checkbox" && kind !== "range") || el.isContentEditable;
}

export function useDrive(send: (forward: number, turn: number) => void, enabled: boolean) {
  const held = useRef(new Set<string>());
  const last = useRef<[number, number]>([0, 0]);
  const sendRef = useRef(send);
  sendRef.current = send;

  useEffect(() => {
    if (!enabled) return;
    const emit = (forward: number, turn: number) => {
      const [f0, t0] = last.current;
      if (Math.abs(forward - f0) < 1e-9 && Math.abs(turn - t0) < 1e-9) return;
      last.current = [forward, turn];
      sendRef.current(forward, turn);
    };
    const fromKeys = () => {
      let forward = 0;
      let turn = 0;
      for (const key of held.current) {
        forward += KEYS[key][0];
        turn += KEYS[key][1];
      }
      emit(Math.max(-1, Math.min(1, forward)), Math.max(-1, Math.min(1, turn)));
    };
    const down = (event: KeyboardEvent) => {
      if (!(event.key in KEYS) || typing(event.target)) return;
      event.preventDefault(); // no scrolling while driving
      if (!held.current.has(event.key)) {
        held.current.add(event.key);
        fromKeys();
      }
    };
    const up = (event: KeyboardEvent) => {
      if (!(event.key in KEYS)) return;
      held.current.delete(event.key);
      fromKeys();
    };
    const blur = () => {
      held.current.clear();
      emit(0, 0);
    };
    let frame = 0;
    let stick = false;
    const poll = () => {
      const pads = navigator.getGamepads ? navigator.getGamepads() : [];
      const pad = Array.from(pads).find((p) => p && p.connected);
      if (pad && pad.axes.length >= 2) {
        const axis = (v: number) => (Math.abs(v) < DEADZONE ? 0 : v);
        const forward = -axis(pad.axes[1]);
        const turn = -axis(pad.axes[0]);
        if (forward || turn) {
          stick = true;
          const [f0, t0] = last.current;
          if (Math.abs(forward - f0) >= STEP || Math.abs(turn - t0) >= STEP) emit(forward, turn);
        } else if (stick) {
          stick = false;
          fromKeys(); // the stick let go: back to the keys (stop, if none is held)
        }
      }
      frame = requestAnimationFrame(poll);
    };
    window.addEventListener("keydown", down);
    window.addEventListener("keyup", up);
    window.addEventListener("blur", blur);
    frame = requestAnimationFrame(poll);
    return () => {
      window.removeEventListener("keydown", down);
      window.removeEventListener("keyup", up);
      window.removeEventListener("blur", blur);
      cancelAnimationFrame(frame);
      held.current.clear();
      last.current = [0, 0];
    };
  }, [enabled]);
}
