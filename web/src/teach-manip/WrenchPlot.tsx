// The wrist wrench as a live line plot: force (fx, fy, fz) and torque (tx, ty, tz) in the tool
// frame over the last few seconds, each panel scaled to what it shows (at least +-1).
import type { WrenchSample } from "./live";

const COLOURS = ["#c8453a", "#2e9d57", "#2f6fd6"];
const WIDTH = 320;
const HEIGHT = 90;

function Panel({ samples, first, title, unit }: { samples: WrenchSample[]; first: number; title: string; unit: string }) {
  const t1 = samples.length ? samples[samples.length - 1][0] : 0;
  const t0 = t1 - 5;
  let scale = 1;
  for (const s of samples) for (let k = 0; k < 3; k++) scale = Math.max(scale, Math.abs(s[first + k]));
  const x = (t: number) => ((t - t0) / 5) * WIDTH;
  const y = (v: number) => HEIGHT / 2 - (v / scale) * (HEIGHT / 2 - 4);
  const names = title === "force" ? ["fx", "fy", "fz"] : ["tx", "ty", "tz"];
  const last = samples[samples.length - 1];
  return (
    <figure className="tm-plot" aria-label={`wrist ${title}`}>
      <svg width={WIDTH} height={HEIGHT} viewBox={`0 0 ${WIDTH} ${HEIGHT}`}>
        <line x1={0} x2={WIDTH} y1={HEIGHT / 2} y2={HEIGHT / 2} stroke="#d7dbe0" />
        {[0, 1, 2].map((k) => (
          <polyline
            key={k}
            fill="none"
            stroke={COLOURS[k]}
            strokeWidth={1.3}
            points={samples.map((s) => `${x(s[0]).toFixed(1)},${y(s[first + k]).toFixed(1)}`).join(" ")}
          />
        ))}
      </svg>
      <figcaption>
        {title} [{unit}] ±{scale.toFixed(scale < 10 ? 1 : 0)}:{" "}
        {names.map((n, k) => (
          <span key={n} style={{ color: COLOURS[k] }}>
            {n} {last ? last[first + k].toFixed(2) : "-"}{" "}
          </span>
        ))}
      </figcaption>
    </figure>
  );
}

export function WrenchPlot({ samples }: { samples: WrenchSample[] }) {
  return (
    <div className="tm-wrench">
      <Panel samples={samples} first={1} title="force" unit="N" />
      <Panel samples={samples} first={4} title="torque" unit="N m" />
    </div>
  );
}
