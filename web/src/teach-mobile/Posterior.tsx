// The particle posterior: per context, each primitive's weight estimate over the context's
// records (on the simplex) with its posterior spread as a band, as the fusion report plots it.
import { colorOf, type ContextPosterior } from "./types";

const W = 230;
const H = 96;
const PAD = 4;
const MAX_PANELS = 6;

export function Posterior({ contexts }: { contexts: ContextPosterior[] }) {
  if (!contexts.length) return <p className="tm-muted">no particle-filter trace (least squares?)</p>;
  return (
    <div className="tm-posterior" role="group" aria-label="Particle posterior">
      {contexts.slice(0, MAX_PANELS).map((c) => (
        <figure key={c.id} className="tm-panel">
          <svg width={W} height={H} role="img" aria-label={`posterior of ${c.id}`}>
            <rect x={0} y={0} width={W} height={H} fill="#fafbfc" stroke="#d7dbe0" />
            {c.names.map((name, k) => {
              const n = c.step.length;
              const x = (i: number) => PAD + (n > 1 ? (i / (n - 1)) * (W - 2 * PAD) : (W - 2 * PAD) / 2);
              const y = (v: number) => H - PAD - Math.max(0, Math.min(1, v)) * (H - 2 * PAD);
              const mean = c.estimates.map((row) => row[k]);
              const spread = c.spread.map((row) => row[k]);
              const upper = mean.map((m, i) => `${x(i)},${y(m + spread[i])}`);
              const lower = mean.map((m, i) => `${x(i)},${y(m - spread[i])}`).reverse();
              return (
                <g key={name}>
                  <polygon points={[...upper, ...lower].join(" ")} fill={colorOf(name)} opacity={0.15} />
                  <polyline
                    points={mean.map((m, i) => `${x(i)},${y(m)}`).join(" ")}
                    fill="none"
                    stroke={colorOf(name)}
                    strokeWidth={1.5}
                  >
                    <title>{`${name}: ${mean[mean.length - 1]?.toFixed(3)} ± ${spread[spread.length - 1]?.toFixed(3)}`}</title>
                  </polyline>
                </g>
              );
            })}
          </svg>
          <figcaption>
            {c.id} · {c.steps} records
          </figcaption>
        </figure>
      ))}
    </div>
  );
}
