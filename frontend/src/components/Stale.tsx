/** The flag of a real-robot trial left waiting for the operator past the lab's limit. */
import { Link } from "react-router-dom";
import { can, useSession } from "../auth";
import { useStaleTrials } from "../operator/api";
import { fmtWaited, staleByCampaign, type StaleFlag } from "../transforms/stale";

/** Waiting grows with time, not with events: poll. */
const STALE_POLL_MS = 15_000;

/** Stale flags per campaign id (GET /api/operator/stale needs the operator role or higher). */
export function useStaleFlags(): Map<number, StaleFlag> {
  const { me } = useSession();
  const stale = useStaleTrials(can.operate(me?.role), STALE_POLL_MS);
  return staleByCampaign(stale.data ?? [], stale.dataUpdatedAt);
}

function waitedText(flag: StaleFlag): string {
  return `waiting for the operator ${fmtWaited(flag.waitedS)}`;
}

export function StaleBadge({ flag }: { flag: StaleFlag | undefined }) {
  if (!flag) return null;
  return (
    <div className="badge status-failed stale-badge" data-testid="stale-flag" title={`trial ${flag.trialId} on ${flag.robotName} since ${flag.waitingSince.toLocaleString()}`}>
      {waitedText(flag)}
    </div>
  );
}

export function StaleBanner({ flag }: { flag: StaleFlag | undefined }) {
  if (!flag) return null;
  return (
    <div className="notice notice-danger" role="status" data-testid="stale-banner">
      Trial {flag.trialId} has been {waitedText(flag)} (since {flag.waitingSince.toLocaleString()}), past the lab's
      limit; it stays open. <Link to="/operator">Open the operator page</Link> to run it on {flag.robotName}.
    </div>
  );
}
