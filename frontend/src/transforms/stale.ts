/** Trials left waiting for the operator past the lab's limit, as flags per campaign. */
import type { OperatorTrial } from "../operator/api";

/** The fields of GET /api/operator/stale's trials that a flag needs. */
export type StaleTrial = Pick<OperatorTrial, "id" | "campaign_id" | "robot_name" | "waiting_since">;

export interface StaleFlag {
  trialId: number;
  robotName: string;
  waitingSince: Date;
  waitedS: number;
}

/** An ISO time; one without a zone is the server's UTC. */
export function parseServerTime(iso: string): Date {
  return new Date(/(Z|[+-]\d\d:?\d\d)$/.test(iso) ? iso : `${iso}Z`);
}

/** Each campaign's longest-waiting stale trial, with how long it has waited at nowMs. */
export function staleByCampaign(trials: readonly StaleTrial[], nowMs: number): Map<number, StaleFlag> {
  const flags = new Map<number, StaleFlag>();
  for (const trial of trials) {
    const waitingSince = parseServerTime(trial.waiting_since);
    const waitedS = Math.max(0, (nowMs - waitingSince.getTime()) / 1000);
    const known = flags.get(trial.campaign_id);
    if (!known || waitedS > known.waitedS)
      flags.set(trial.campaign_id, { trialId: trial.id, robotName: trial.robot_name, waitingSince, waitedS });
  }
  return flags;
}

/** "45 s", "17 min", "2 h 05 min", "3 d 4 h": a wait in the largest units that matter. */
export function fmtWaited(seconds: number): string {
  const s = Math.floor(seconds);
  if (s < 60) return `${s} s`;
  const min = Math.floor(s / 60);
  if (min < 60) return `${min} min`;
  const h = Math.floor(min / 60);
  if (h < 24) return `${h} h ${String(min % 60).padStart(2, "0")} min`;
  return `${Math.floor(h / 24)} d ${h % 24} h`;
}
