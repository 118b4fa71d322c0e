/** The operator's place beside the field: pick a robot, then run and score its trials one at a time. */
import { useState } from "react";
import { Link, Route, Routes, useParams } from "react-router-dom";
import { StatusBadge } from "../components/bits";
import { CommandedPreview } from "../components/CommandedPreview";
import { Empty, QueryView } from "../components/States";
import { useOperatorTrial, useRobotQueue, useRobotQueues, type OperatorTrial, type Submission } from "./api";
import { ParameterSet } from "./ParameterSet";
import { ScoreForm } from "./ScoreForm";
import { Timer } from "./Timer";
import "./operator.css";

export function OperatorPage() {
  return (
    <Routes>
      <Route index element={<RobotList />} />
      <Route path="robots/:robotId" element={<RobotQueuePage />} />
    </Routes>
  );
}

function RobotList() {
  const queues = useRobotQueues();
  return (
    <section className="page op-page">
      <h1>Operator</h1>
      <QueryView query={queues} what="the robots">
        {(rows) =>
          rows.length === 0 ? (
            <Empty title="No robot is registered.">A scientist registers robots and starts their campaigns.</Empty>
          ) : (
            <ul className="op-robots">
              {rows.map((row) => (
                <li key={row.robot.id}>
                  <Link className="op-robot card" to={`robots/${row.robot.id}`}>
                    <strong>{row.robot.name}</strong>
                    <span>{row.waiting === 0 ? "nothing to run" : `${row.waiting} trial(s) waiting`}</span>
                    {row.next_trial?.stale && <span className="badge status-failed">waiting too long</span>}
                  </Link>
                </li>
              ))}
            </ul>
          )
        }
      </QueryView>
    </section>
  );
}

function RobotQueuePage() {
  const robotId = Number(useParams().robotId);
  const queue = useRobotQueue(robotId);
  const [last, setLast] = useState<Submission | null>(null);
  const [correcting, setCorrecting] = useState(false);
  const lastTrial = useOperatorTrial(last?.trial.id ?? null);
  return (
    <section className="page op-page">
      <p>
        <Link to="/operator">← All robots</Link>
      </p>
      <QueryView query={queue} what="the robot's queue">
        {({ robot, waiting, next_trial: trial }) => (
          <>
            <h1>{robot.name}</h1>
            {last && (
              <LastEntry
                done={last}
                trial={lastTrial.data ?? last.trial}
                correcting={correcting}
                onCorrect={() => setCorrecting(true)}
                onCorrected={(done) => {
                  setLast(done);
                  setCorrecting(false);
                }}
              />
            )}
            {trial === null ? (
              <Empty title="No trial is waiting for this robot.">
                A running real-robot campaign of {robot.name} puts its trials here, one at a time.
              </Empty>
            ) : (
              <TrialPanel
                key={trial.id}
                trial={trial}
                waiting={waiting}
                onDone={(done) => {
                  setLast(done);
                  setCorrecting(false);
                }}
              />
            )}
          </>
        )}
      </QueryView>
    </section>
  );
}

function TrialPanel({ trial, waiting, onDone }: { trial: OperatorTrial; waiting: number; onDone: (d: Submission) => void }) {
  return (
    <div className="op-layout">
      <section className="card op-card" aria-label="Trial">
        <h2>
          Trial {trial.id} <StatusBadge status={trial.status} />
        </h2>
        <p className="op-where">
          {trial.campaign_name}: iteration {trial.iteration} of {trial.n_iter}, policy {trial.position} of{" "}
          {trial.n_policies}
          {trial.proposal > 0 && ` (run again, attempt ${trial.proposal + 1})`}; {waiting} waiting
        </p>
        {trial.stale && (
          <p className="notice" role="alert">
            This trial has waited since {new Date(trial.waiting_since).toLocaleTimeString()}: past the lab's limit.
          </p>
        )}
        <p className="op-task">{trial.task_text}</p>
        <Timer durationS={Number(trial.task.duration_s ?? 20)} />
      </section>
      <ScoreForm trial={trial} mode="score" onDone={onDone} />
      <ParameterSet trial={trial} />
      <div className="op-wide">
        <CommandedPreview trialId={trial.id} />
      </div>
    </div>
  );
}

function LastEntry(props: {
  done: Submission;
  trial: OperatorTrial;
  correcting: boolean;
  onCorrect: () => void;
  onCorrected: (done: Submission) => void;
}) {
  const { done, trial, correcting } = props;
  const canCorrect = trial.status === "scored" || trial.status === "succeeded";
  return (
    <section className="card op-card op-last" aria-label="Last entry">
      <p role="status">
        {done.message}
        {done.iteration_closed && " Next: the new iteration's first trial."}
      </p>
      {canCorrect && !correcting && (
        <button type="button" className="op-button" onClick={props.onCorrect}>
          Correct trial {trial.id}
        </button>
      )}
      {correcting && <ScoreForm trial={trial} mode="correct" onDone={props.onCorrected} />}
      {trial.scores.length > 0 && (
        <details>
          <summary>Audit trail of trial {trial.id}</summary>
          <ul className="op-trail">
            {trial.scores.map((s) => (
              <li key={s.id}>
                {new Date(s.created_at).toLocaleString()} · {s.operator}:{" "}
                {s.invalid
                  ? `invalid (${s.note})`
                  : `${s.distance_m} m, stability ${s.stability}${s.fell ? ", fell" : ""} → ${s.fitness?.toFixed(2)}`}
                {s.applied ? " · learned from" : s.superseded_by_id ? " · replaced" : " · recorded only"}
              </li>
            ))}
          </ul>
        </details>
      )}
    </section>
  );
}
