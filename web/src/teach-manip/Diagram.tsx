// What recognition found: the behavior diagram (the recognised sequence with each behavior's
// span) and the per-sample strips (demonstrated, raw SVM, voted), coloured per behavior.

export interface Segment {
  label: string;
  start: number;
  end: number;
}

export interface Recognition {
  sequence: string[];
  segments: Segment[];
  model: string;
  demonstration: string;
  plot: string;
  diagram: string;
  frame_accuracy_raw?: number;
  frame_accuracy_final?: number;
  segment_edit_distance?: number;
  true_sequence?: string[];
  samples: { every: number; t: number[]; raw: string[]; final: string[]; demonstrated: string[] | null };
}

const PALETTE = ["#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"];

export function colourOf(labels: string[]) {
  const order = Array.from(new Set(labels));
  return (label: string) => PALETTE[order.indexOf(label) % PALETTE.length];
}

function Strip({ name, labels, colour }: { name: string; labels: string[]; colour: (l: string) => string }) {
  const n = labels.length;
  const runs: { label: string; from: number; to: number }[] = [];
  labels.forEach((l, i) => {
    const last = runs[runs.length - 1];
    if (last && last.label === l) last.to = i + 1;
    else runs.push({ label: l, from: i, to: i + 1 });
  });
  return (
    <div className="tm-strip">
      <span className="tm-strip-name">{name}</span>
      <svg width="100%" height="14" viewBox={`0 0 ${n} 1`} preserveAspectRatio="none" aria-label={`${name} labels`}>
        {runs.map((r, k) => (
          <rect key={k} x={r.from} width={r.to - r.from} y={0} height={1} fill={colour(r.label)}>
            <title>{r.label}</title>
          </rect>
        ))}
      </svg>
    </div>
  );
}

export function DiagramView({ result, stamp }: { result: Recognition; stamp: number }) {
  const s = result.samples;
  const colour = colourOf([...(s.demonstrated ?? []), ...result.sequence, ...s.raw]);
  return (
    <div className="tm-result">
      <ol className="tm-diagram" aria-label="behavior diagram">
        {result.segments.map((seg, k) => (
          <li key={k} className="tm-node" style={{ borderColor: colour(seg.label) }}>
            {k > 0 && (
              <span className="tm-arrow" aria-hidden>
                →
              </span>
            )}
            <span className="tm-node-name">{seg.label}</span>
            <span className="tm-node-span">
              {seg.start.toFixed(1)}–{seg.end.toFixed(1)} s
            </span>
          </li>
        ))}
      </ol>
      <p className="tm-scores">
        {result.frame_accuracy_final !== undefined && (
          <>
            frame accuracy: raw {(100 * (result.frame_accuracy_raw ?? 0)).toFixed(1)} %, voted{" "}
            {(100 * result.frame_accuracy_final).toFixed(1)} %; segment edit distance{" "}
            {result.segment_edit_distance}.{" "}
          </>
        )}
        Diagram with its switching conditions: <a href={`/api/files/${result.diagram}`}>{result.diagram}</a>
      </p>
      {s.demonstrated && <Strip name="demonstrated" labels={s.demonstrated} colour={colour} />}
      <Strip name="raw (per sample)" labels={s.raw} colour={colour} />
      <Strip name="voted" labels={s.final} colour={colour} />
      <img className="tm-figure" alt="recognition plot" src={`/api/files/${result.plot}?v=${stamp}`} />
    </div>
  );
}
