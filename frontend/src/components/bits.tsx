/** Small shared pieces: status badge, progress bar, live-connection dot. */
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
