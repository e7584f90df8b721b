// The 2D world on a canvas: the map, the robot's trail, laser hits, sonar cones, colour blobs,
// the goal targets, and each active primitive's vote as an arrow from the robot, redrawn on
// every frame the server streams (10 Hz).
import { useEffect, useRef } from "react";
import { colorOf, type Frame, type WorldInfo } from "./types";

const WIDTH = 760;
const HEIGHT = 520; // at most; less for a wide world
const VOTE_LENGTH = 1.0; // [m] drawn length of a unit vote
const TRAIL = 2000; // poses kept for the trail
const CAMERA_ORIGIN: [number, number] = [0.12, 0.0];

interface Props {
  world: WorldInfo | null;
  frame: Frame | null;
  mapUrl: string | null;
}

export function WorldCanvas({ world, frame, mapUrl }: Props) {
  const canvas = useRef<HTMLCanvasElement>(null);
  const map = useRef<HTMLImageElement | null>(null);
  const trail = useRef<[number, number][]>([]);

  useEffect(() => {
    trail.current = [];
    if (!mapUrl) {
      map.current = null;
      return;
    }
    const image = new Image();
    image.onload = () => {
      map.current = image;
      draw();
    };
    image.src = mapUrl;
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, [mapUrl]);

  useEffect(() => {
    if (frame && world && frame.world === world.world) {
      const last = trail.current[trail.current.length - 1];
      if (!last || last[0] !== frame.pose[0] || last[1] !== frame.pose[1]) {
        trail.current.push([frame.pose[0], frame.pose[1]]);
        if (trail.current.length > TRAIL) trail.current.shift();
      }
    }
    draw();
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, [frame, world]);

  function draw() {
    const el = canvas.current;
    if (!el) return;
    const ctx = el.getContext("2d");
    if (!ctx) return;
    ctx.fillStyle = "#eef0f3";
    ctx.fillRect(0, 0, el.width, el.height);
    if (!world) {
      ctx.fillStyle = "#6b7480";
      ctx.font = "14px system-ui";
      ctx.fillText("pick a world", 16, 28);
      return;
    }
    const [xmin, ymin, xmax, ymax] = world.bounds;
    const s = Math.min(el.width / (xmax - xmin), el.height / (ymax - ymin));
    const X = (x: number) => (x - xmin) * s;
    const Y = (y: number) => (ymax - y) * s;
    if (map.current) {
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(map.current, 0, 0, (xmax - xmin) * s, (ymax - ymin) * s);
    }
    for (const t of world.targets) {
      ctx.fillStyle = t.color;
      ctx.beginPath();
      ctx.arc(X(t.x), Y(t.y), Math.max(4, 0.25 * s), 0, 2 * Math.PI);
      ctx.fill();
    }
    if (trail.current.length > 1) {
      ctx.strokeStyle = "rgba(47, 111, 214, 0.6)";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      trail.current.forEach(([x, y], i) => (i ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))));
      ctx.stroke();
    }
    if (!frame || frame.world !== world.world) return;
    const [px, py, th] = frame.pose;
    const c = Math.cos(th);
    const sn = Math.sin(th);
    // robot frame (forward x, left y) to canvas
    const P = (rx: number, ry: number): [number, number] => [
      X(px + rx * c - ry * sn),
      Y(py + rx * sn + ry * c),
    ];

    // sonar cones
    ctx.fillStyle = "rgba(47, 111, 214, 0.10)";
    ctx.strokeStyle = "rgba(47, 111, 214, 0.35)";
    ctx.lineWidth = 1;
    frame.sonar.forEach((r, i) => {
      const [ox, oy] = world.sonar.origins[i];
      const a = world.sonar.angles[i];
      const [cx, cy] = P(ox, oy);
      const heading = -(th + a); // canvas angles run clockwise
      const half = world.sonar.cone / 2;
      const echo = r < world.sonar.max_range - 1e-6; // no echo: only the cone's outline
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.arc(cx, cy, r * s, heading - half, heading + half);
      ctx.closePath();
      if (echo) ctx.fill();
      ctx.globalAlpha = echo ? 1 : 0.35;
      ctx.stroke();
      ctx.globalAlpha = 1;
    });

    // laser hits
    ctx.fillStyle = "#c8453a";
    const [lx, ly] = world.laser.origin;
    frame.laser.forEach((r, i) => {
      if (r >= world.laser.max_range - 1e-6) return;
      const a = world.laser.angles[i];
      const [hx, hy] = P(lx + r * Math.cos(a), ly + r * Math.sin(a));
      ctx.fillRect(hx - 1, hy - 1, 2, 2);
    });

    // colour blobs the camera sees
    for (const b of frame.blobs) {
      const [bx, by] = P(
        CAMERA_ORIGIN[0] + b.range * Math.cos(b.bearing),
        CAMERA_ORIGIN[1] + b.range * Math.sin(b.bearing),
      );
      ctx.strokeStyle = b.color;
      ctx.lineWidth = 2;
      ctx.setLineDash([4, 3]);
      ctx.beginPath();
      ctx.moveTo(...P(...CAMERA_ORIGIN));
      ctx.lineTo(bx, by);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.beginPath();
      ctx.arc(bx, by, 6, 0, 2 * Math.PI);
      ctx.stroke();
    }

    // the robot's footprint and heading
    const { length, width } = world.robot;
    ctx.fillStyle = frame.collision ? "#c8453a" : "#1d2430";
    ctx.beginPath();
    const corners: [number, number][] = [
      [length / 2, width / 2],
      [-length / 2, width / 2],
      [-length / 2, -width / 2],
      [length / 2, -width / 2],
    ];
    corners.forEach(([rx, ry], i) => (i ? ctx.lineTo(...P(rx, ry)) : ctx.moveTo(...P(rx, ry))));
    ctx.closePath();
    ctx.fill();
    ctx.strokeStyle = "white";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(...P(0, 0));
    ctx.lineTo(...P(length / 2, 0));
    ctx.stroke();

    // every active primitive's vote, an arrow in the robot frame
    for (const v of frame.votes) {
      const norm = Math.hypot(v.x, v.y);
      if (!v.active || norm < 1e-6) continue;
      arrow(ctx, P(0, 0), P(v.x * VOTE_LENGTH, v.y * VOTE_LENGTH), colorOf(v.name));
    }
  }

  // the canvas takes the world's aspect, at most WIDTH x HEIGHT
  const scale = world
    ? Math.min(WIDTH / (world.bounds[2] - world.bounds[0]), HEIGHT / (world.bounds[3] - world.bounds[1]))
    : 1;
  const width = world ? Math.round((world.bounds[2] - world.bounds[0]) * scale) : WIDTH;
  const height = world ? Math.round((world.bounds[3] - world.bounds[1]) * scale) : HEIGHT;
  useEffect(draw, [width, height]); // a new size clears the canvas: draw again
  return (
    <canvas
      ref={canvas}
      width={width}
      height={height}
      className="tm-canvas"
      role="img"
      aria-label="the robot's world"
    />
  );
}

function arrow(
  ctx: CanvasRenderingContext2D,
  [x0, y0]: [number, number],
  [x1, y1]: [number, number],
  color: string,
) {
  const angle = Math.atan2(y1 - y0, x1 - x0);
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.lineWidth = 2.5;
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1, y1);
  ctx.stroke();
  ctx.beginPath();
  ctx.moveTo(x1, y1);
  ctx.lineTo(x1 - 9 * Math.cos(angle - 0.4), y1 - 9 * Math.sin(angle - 0.4));
  ctx.lineTo(x1 - 9 * Math.cos(angle + 0.4), y1 - 9 * Math.sin(angle + 0.4));
  ctx.closePath();
  ctx.fill();
}
