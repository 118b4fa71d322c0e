/** Small shared pieces: status badge, progress bar, live-connection dot, the twin's notice. */
import type { ReactNode } from "react";
import type { LiveState } from "../api/live";

export function StatusBadge({ status }: { status: string }) {
  return <span className={`badge status-${status}`}>{status.replace("_", " ")}</span>;
}

export function Progress({ done, total }: { done: number; total: number }) {
  const fraction = total > 0 ? Math.min(1, done / total) : 0;
  return (
    <span className="progress-cell" title={`iteration ${done} of ${total}`}>
      <span className="progress" role="progressbar" aria-valuenow={done} aria-valuemax={total}>
        <span style={{ width: `${fraction * 100}%` }} />
      </span>
      {done} / {total}
    </span>
  );
}

const LIVE_TEXT: Record<LiveState, string> = {
  connecting: "connecting…",
  live: "live",
  offline: "offline: retrying",
};

export function LiveDot({ state }: { state: LiveState }) {
  return (
    <span className={`live live-${state}`} data-live={state}>
      {LIVE_TEXT[state]}
    </span>
  );
}

/** A twin's results are walked in simulation (docs/real-robot.md, "Twins"): every page that shows
 * them says so. */
export function TwinNotice({ children }: { children?: ReactNode }) {
  return (
    <div className="notice" role="note" data-testid="twin-banner">
      <strong>twin: results are simulated.</strong>{" "}
      {children ?? "This campaign runs on a simulated twin of the NAO: its operator's entries score walks in the simulator, not on a robot."}
    </div>
  );
}

/** The short form, for a row of a list. */
export function TwinBadge() {
  return <span className="badge" data-testid="twin-mark" title="a simulated twin of the NAO">twin: results are simulated</span>;
}
