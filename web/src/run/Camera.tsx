// The robot's camera (GET /api/runs/current/camera): the manipulator's head camera or the mobile
// robot's map with its pose, fetched one frame after another, at most 10 a second. While the
// arm is being dragged, pressing and dragging on the picture moves the hand's target there.
import { useEffect, useRef, useState, type PointerEvent } from "react";

export function Camera(props: { active: boolean; onDrag?: (u: number, v: number) => void }) {
  const { active, onDrag } = props;
  const [src, setSrc] = useState<string | null>(null);
  const [mark, setMark] = useState<{ u: number; v: number } | null>(null);
  const current = useRef<string | null>(null);
  const sent = useRef(0);
  useEffect(() => {
    let stopped = false;
    let timer = 0;
    const next = async () => {
      const began = performance.now();
      let wait = 100;
      try {
        const response = await fetch(`/api/runs/current/camera`, { cache: "no-store" });
        if (response.status === 200) {
          const url = URL.createObjectURL(await response.blob());
          if (stopped) return URL.revokeObjectURL(url);
          if (current.current) URL.revokeObjectURL(current.current);
          current.current = url;
          setSrc(url);
        } else {
          wait = 1000; // no run, or no frame yet
        }
      } catch {
        wait = 1000;
      }
      if (!stopped) {
        const pause = active ? Math.max(0, wait - (performance.now() - began)) : 1000;
        timer = window.setTimeout(next, pause);
      }
    };
    next();
    return () => {
      stopped = true;
      window.clearTimeout(timer);
    };
  }, [active]);
  useEffect(() => {
    if (!onDrag) setMark(null);
  }, [onDrag]);

  const point = (e: PointerEvent<HTMLImageElement>, force: boolean) => {
    if (!onDrag || (!force && e.buttons === 0)) return;
    e.preventDefault();
    const box = e.currentTarget.getBoundingClientRect();
    const u = Math.min(1, Math.max(0, (e.clientX - box.left) / box.width));
    const v = Math.min(1, Math.max(0, (e.clientY - box.top) / box.height));
    setMark({ u, v });
    const now = performance.now();
    if (force || now - sent.current > 100) {
      sent.current = now;
      onDrag(u, v);
    }
  };

  return (
    <div className="run-camera panel">
      <h3>Camera{onDrag ? ": drag the gripper's target on the picture" : ""}</h3>
      {src ? (
        <div className="run-camera-view">
          <img
            src={src}
            alt="the robot's camera"
            draggable={false}
            className={onDrag ? "dragging" : undefined}
            onPointerDown={(e) => point(e, true)}
            onPointerMove={(e) => point(e, false)}
            onPointerUp={(e) => point(e, true)}
          />
          {mark && (
            <span
              className="run-target"
              style={{ left: `${mark.u * 100}%`, top: `${mark.v * 100}%` }}
            />
          )}
        </div>
      ) : (
        <p className="muted">no picture yet: start a run</p>
      )}
    </div>
  );
}
