/** A real trial's audit trail: every entry, who made it and when, and what became of it. */
import type { components } from "../api/schema";

export type ScoreRow = components["schemas"]["ScoreOut"];

/** The entry in force: the latest that is not an invalid run (a correction supersedes the one before). */
export function currentEntry(scores: readonly ScoreRow[]): ScoreRow | undefined {
  return [...scores].reverse().find((s) => !s.invalid);
}

/** What became of an entry: told to the engine, replaced, waiting for its iteration, or kept aside. */
export function entryFate(score: ScoreRow, scores: readonly ScoreRow[], trialStatus: string): string {
  if (score.invalid) return "invalid run: the policy runs again";
  if (score.applied) return "learned from";
  if (score.superseded_by_id !== null) return "replaced by a correction";
  if (trialStatus === "scored" && currentEntry(scores)?.id === score.id) return "current: learned when the iteration closes";
  return "recorded only: its iteration had already advanced";
}

export function AuditTrail({ scores, trialStatus, open = false }: { scores: readonly ScoreRow[]; trialStatus: string; open?: boolean }) {
  if (scores.length === 0) return <p className="muted">No entry yet.</p>;
  return (
    <details open={open}>
      <summary>Audit trail ({scores.length} {scores.length === 1 ? "entry" : "entries"})</summary>
      <ol className="op-trail" aria-label="Audit trail">
        {scores.map((s) => (
          <li key={s.id}>
            <span className="muted">{new Date(s.created_at).toLocaleString()}</span> · <strong>{s.operator}</strong>:{" "}
            {s.invalid
              ? `invalid (${s.note})`
              : `${s.distance_m?.toFixed(2)} m, stability ${s.stability}${s.fell ? ", fell" : ""} → fitness ${s.fitness?.toFixed(2)}`}
            {!s.invalid && s.note && <> · “{s.note}”</>}
            {" · "}
            <em>{entryFate(s, scores, trialStatus)}</em>
          </li>
        ))}
      </ol>
    </details>
  );
}
