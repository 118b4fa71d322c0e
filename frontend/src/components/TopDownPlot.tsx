/** The walk from above: the task's intended path (dashed), the centre of mass's track, and the
 * final error e from the walk's end to the path. */
import { useTrialPath } from "../api/queries";
import { asXY, topDown } from "../transforms/topDown";
import { fmt } from "./format";
import { QueryView } from "./States";

export function TopDownPlot({ trialId }: { trialId: number }) {
  const path = useTrialPath(trialId, true);
  return (
    <section className="card topdown" aria-label="Top-down view">
      <h2>From above</h2>
      <QueryView query={path} what="the walk's track">
        {(data) => {
          const g = topDown(asXY(data.intended_path_xy_m), asXY(data.com_xy_m));
          const w = g.strokeM;
          const [vx, vy, vs] = g.viewBox.split(" ").map(Number) as [number, number, number];
          return (
            <>
              <svg viewBox={g.viewBox} className="topdown-svg" role="img" aria-label={`Intended path and centre-of-mass track of trial ${trialId}`} data-testid="topdown">
                <polyline points={g.path} fill="none" style={{ stroke: "var(--chart-rule)" }} strokeWidth={w * 1.5} strokeDasharray={`${w * 6} ${w * 4}`} data-testid="topdown-path" />
                <polyline points={g.com} fill="none" style={{ stroke: "var(--chart-x)" }} strokeWidth={w * 2} data-testid="topdown-com" />
                {g.start && <circle cx={g.start[0]} cy={-g.start[1]} r={w * 4} style={{ fill: "var(--chart-start)" }} />}
                {g.end && <circle cx={g.end[0]} cy={-g.end[1]} r={w * 4} style={{ fill: "var(--chart-end)" }} />}
                {g.error && (
                  <line x1={g.error.from[0]} y1={-g.error.from[1]} x2={g.error.to[0]} y2={-g.error.to[1]} style={{ stroke: "var(--chart-end)" }} strokeWidth={w * 1.5} data-testid="topdown-error" />
                )}
                <g>
                  <line x1={vx + vs * 0.05} y1={vy + vs * 0.95} x2={vx + vs * 0.05 + g.scaleM} y2={vy + vs * 0.95} style={{ stroke: "var(--ink)" }} strokeWidth={w * 1.5} />
                  <text x={vx + vs * 0.05} y={vy + vs * 0.93} fontSize={vs * 0.035} style={{ fill: "var(--ink)" }}>
                    {g.scaleM} m
                  </text>
                </g>
              </svg>
              <p className="muted topdown-legend">
                <span className="key key-path" /> intended path · <span className="key key-com" /> centre of mass · start{" "}
                <span className="dot dot-start" /> end <span className="dot dot-end" /> ·{" "}
                <strong data-testid="topdown-e">e = {fmt(data.e_m, 3)} m</strong> (final distance from the path)
              </p>
            </>
          );
        }}
      </QueryView>
    </section>
  );
}
