/** The entry for one trial: distance, stability, fell and a note; or "mark invalid" with a reason.
 * Also the correction form (``mode="correct"``), which says whether it still rewrites history. */
import { useState, type FormEvent } from "react";
import { explain, newKey, useEntry, type OperatorTrial, type Submission } from "./api";

interface Props {
  trial: OperatorTrial;
  mode: "score" | "correct";
  onDone: (done: Submission) => void;
}

export function ScoreForm({ trial, mode, onDone }: Props) {
  const entry = useEntry(trial.robot_id);
  // One key per entry the operator means: a double click or a retry sends the same key again.
  const [key, setKey] = useState(newKey);
  const [distance, setDistance] = useState("");
  const [stability, setStability] = useState("");
  const [fell, setFell] = useState(false);
  const [note, setNote] = useState("");
  const [reason, setReason] = useState("");
  const [invalidOpen, setInvalidOpen] = useState(false);
  const [error, setError] = useState<string | null>(null);
  const { stability_min: low, stability_max: high, max_distance_m: farthest } = trial.scoring;

  async function send(action: "score" | "correct" | "invalidate") {
    setError(null);
    try {
      const done =
        action === "invalidate"
          ? await entry.mutateAsync({ action, trialId: trial.id, body: { idempotency_key: key, reason } })
          : await entry.mutateAsync({
              action,
              trialId: trial.id,
              body: { idempotency_key: key, distance_m: Number(distance), stability: Number(stability), fell, note },
            });
      setKey(newKey());
      onDone(done);
    } catch (e) {
      setError(explain(e));
    }
  }

  function submit(event: FormEvent) {
    event.preventDefault();
    if (distance.trim() === "" || !Number.isFinite(Number(distance))) {
      setError("distance_m: enter the distance walked, in metres");
      return;
    }
    if (stability.trim() === "" || !Number.isFinite(Number(stability))) {
      setError(`stability: enter a score from ${low} to ${high}`);
      return;
    }
    void send(mode);
  }

  const busy = entry.isPending;
  return (
    <section className="card op-card" aria-label={mode === "score" ? "Score" : "Correction"}>
      <h2>{mode === "score" ? "Score this run" : `Correct trial ${trial.id}`}</h2>
      {mode === "correct" && (
        <p className="notice" role="note">
          {trial.correction_rewrites_history
            ? "Its iteration is still open: the correction replaces the score the engine will learn from."
            : "Its iteration has already advanced: the correction is recorded in the audit trail but rewrites no history."}
        </p>
      )}
      <form className="op-form" onSubmit={submit} noValidate>
        <label>
          Distance walked (m)
          <input
            name="distance_m"
            type="number"
            inputMode="decimal"
            step="0.01"
            min={0}
            max={farthest}
            value={distance}
            onChange={(e) => setDistance(e.target.value)}
          />
        </label>
        <label>
          Stability ({low} to {high})
          <input
            name="stability"
            type="number"
            inputMode="decimal"
            step="0.5"
            min={low}
            max={high}
            value={stability}
            onChange={(e) => setStability(e.target.value)}
          />
        </label>
        <label className="op-check">
          <input type="checkbox" name="fell" checked={fell} onChange={(e) => setFell(e.target.checked)} />
          The robot fell
        </label>
        <label>
          Note
          <textarea name="note" rows={2} value={note} onChange={(e) => setNote(e.target.value)} />
        </label>
        {error && (
          <p className="field-error op-error" role="alert">
            {error}
          </p>
        )}
        <button type="submit" className="op-button op-submit primary" disabled={busy}>
          {busy ? "Sending…" : mode === "score" ? "Submit score" : "Submit correction"}
        </button>
      </form>
      {mode === "score" && (
        <div className="op-invalid">
          {!invalidOpen ? (
            <button type="button" className="op-button danger" onClick={() => setInvalidOpen(true)}>
              Mark invalid…
            </button>
          ) : (
            <form
              className="op-form"
              onSubmit={(e) => {
                e.preventDefault();
                if (reason.trim() === "") setError("reason: say why the run does not count");
                else void send("invalidate");
              }}
            >
              <label>
                Why does this run not count? (the same policy is run again)
                <input name="reason" value={reason} onChange={(e) => setReason(e.target.value)} placeholder="the battery died" />
              </label>
              <button type="submit" className="op-button danger" disabled={busy}>
                Mark invalid
              </button>
            </form>
          )}
        </div>
      )}
    </section>
  );
}
