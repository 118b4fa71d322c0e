/** The entry for one trial: distance, stability, fell and a note; or "mark invalid" with a reason.
 * Also the correction form (``mode="correct"``): it starts from the trial's current entry (so
 * correcting only the distance keeps a fall), names the trial and its campaign, and says whether
 * it still rewrites history. Numbers take a comma or a point (the shared NumberInput); the form
 * shows what will be recorded before it is sent. */
import { useState, type FormEvent } from "react";
import { NumberInput } from "../components/NumberInput";
import { numberText } from "../transforms/decimal";
import { checkEntry, describeScale } from "../transforms/entry";
import { currentEntry } from "./AuditTrail";
import { explain, newKey, useEntry, type OperatorTrial, type Submission } from "./api";

interface Props {
  trial: OperatorTrial;
  mode: "score" | "correct";
  onDone: (done: Submission) => void;
  onCancel?: () => void;
}

export function ScoreForm({ trial, mode, onDone, onCancel }: Props) {
  const entry = useEntry(trial.robot_id);
  // One key per entry the operator means: a double click or a retry sends the same key again.
  const [key, setKey] = useState(newKey);
  // A correction starts from the entry it corrects; a new score from nothing.
  const [current] = useState(() => (mode === "correct" ? currentEntry(trial.scores) : undefined));
  const [distance, setDistance] = useState(current?.distance_m != null ? numberText(current.distance_m) : "");
  const [stability, setStability] = useState(current?.stability != null ? numberText(current.stability) : "");
  const [fell, setFell] = useState(current?.fell ?? false);
  const [note, setNote] = useState(current?.note ?? "");
  const [reason, setReason] = useState("");
  const [invalidOpen, setInvalidOpen] = useState(false);
  const [error, setError] = useState<string | null>(null);
  const [tried, setTried] = useState(false);
  const scale = trial.scoring;
  const checked = checkEntry({ distance, stability, fell }, scale);
  const shownErrors = checked.ok ? {} : checked.errors;
  const typed = (field: "distance_m" | "stability") =>
    tried || (field === "distance_m" ? distance.trim() !== "" : stability.trim() !== "");

  async function send(action: "score" | "correct" | "invalidate") {
    setError(null);
    try {
      let done: Submission;
      if (action === "invalidate") {
        done = await entry.mutateAsync({ action, trialId: trial.id, body: { idempotency_key: key, reason } });
      } else {
        if (!checked.ok) return;
        const { distance_m, stability: value } = checked;
        done = await entry.mutateAsync({
          action,
          trialId: trial.id,
          body: { idempotency_key: key, distance_m, stability: value, fell, note },
        });
      }
      setKey(newKey());
      onDone(done);
    } catch (e) {
      setError(explain(e, scale));
    }
  }

  function submit(event: FormEvent) {
    event.preventDefault();
    setTried(true);
    if (!checked.ok) {
      setError(Object.values(checked.errors).join(" "));
      return;
    }
    void send(mode);
  }

  const busy = entry.isPending;
  return (
    <section className={`card op-card${mode === "correct" ? " op-correction" : ""}`} aria-label={mode === "score" ? "Score" : "Correction"}>
      <h2>{mode === "score" ? "3. Score this run" : `Correcting trial ${trial.id} of campaign #${trial.campaign_id}`}</h2>
      {mode === "correct" && (
        <p className="notice" role="note">
          “{trial.campaign_name}”, iteration {trial.iteration}, policy {trial.position}.{" "}
          {current ? "The form starts from its current entry: change only what was wrong. " : ""}
          {trial.correction_rewrites_history
            ? "Its iteration is still open: the correction replaces the score the engine will learn from."
            : "Its iteration has already advanced: the correction is recorded in the audit trail but rewrites no history."}
        </p>
      )}
      <form className="op-form" onSubmit={submit} noValidate>
        <label>
          Distance walked (m)
          <NumberInput
            name="distance_m"
            value={distance}
            onChange={setDistance}
            error={typed("distance_m") ? shownErrors.distance_m : undefined}
            hint={`0 to ${scale.max_distance_m} m; a comma or a point (0,8 or 0.8)`}
          />
        </label>
        <label>
          Stability ({describeScale(scale)})
          <NumberInput
            name="stability"
            value={stability}
            onChange={setStability}
            error={typed("stability") ? shownErrors.stability : undefined}
            hint="judged by eye"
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
        <p className="op-preview" data-testid="entry-preview" aria-live="polite">
          {checked.ok ? (
            <>
              Will record: <strong>{checked.preview}</strong>
            </>
          ) : (
            <span className="muted">Nothing to record yet.</span>
          )}
        </p>
        {error && (
          <p className="field-error op-error" role="alert">
            {error}
          </p>
        )}
        <div className="op-row">
          <button type="submit" className="op-button op-submit primary" disabled={busy}>
            {busy ? "Sending…" : mode === "score" ? "Submit score" : "Submit correction"}
          </button>
          {onCancel && (
            <button type="button" className="op-button" onClick={onCancel}>
              Cancel
            </button>
          )}
        </div>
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
                if (reason.trim() === "") setError("Say why the run does not count.");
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
