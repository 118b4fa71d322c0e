/** The operator's place beside the field: pick a robot, then run and score its trials one at a time. */
import { useState } from "react";
import { Link, Route, Routes, useParams } from "react-router-dom";
import { StatusBadge } from "../components/bits";
import { CommandedPreview } from "../components/CommandedPreview";
import { Empty, QueryView } from "../components/States";
import { AuditTrail } from "./AuditTrail";
import {
  useOperatorTrial,
  useRobotQueue,
  useRobotQueues,
  type OperatorTrial,
  type RobotCampaign,
  type Submission,
} from "./api";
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
            <Empty title="No robot is registered.">
              A scientist or an admin registers robots on the <Link to="/robots">Robots</Link> page, then hands a
              finished simulated campaign off to one.
            </Empty>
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
  // The trial to correct: the one just entered, or after a reload the robot's last scored one.
  const lastId = last?.trial.id ?? queue.data?.last_trial?.id ?? null;
  const lastTrial = useOperatorTrial(lastId);
  return (
    <section className="page op-page">
      <p>
        <Link to="/operator">← All robots</Link>
      </p>
      <QueryView query={queue} what="the robot's queue">
        {({ robot, waiting, next_trial: trial, campaigns, last_trial }) => {
          const shown = lastTrial.data ?? last?.trial ?? last_trial;
          return (
            <>
              <h1>{robot.name}</h1>
              <CampaignNotices campaigns={campaigns} robotName={robot.name} waiting={trial !== null} />
              {shown && (
                <LastEntry
                  done={last?.trial.id === shown.id ? last : null}
                  trial={shown}
                  correcting={correcting}
                  onCorrect={() => setCorrecting(true)}
                  onCancel={() => setCorrecting(false)}
                  onCorrected={(done) => {
                    setLast(done);
                    setCorrecting(false);
                  }}
                />
              )}
              {trial !== null && (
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
          );
        }}
      </QueryView>
    </section>
  );
}

/** Why nothing waits (or what else is going on): paused, finished, draft campaigns of the robot. */
function CampaignNotices({ campaigns, robotName, waiting }: { campaigns: RobotCampaign[]; robotName: string; waiting: boolean }) {
  const paused = campaigns.filter((c) => c.status === "paused");
  const latest = campaigns[0];
  return (
    <>
      {paused.map((c) => (
        <p key={c.id} className="notice" role="status" data-testid="paused-notice">
          Campaign <Link to={`/campaigns/${c.id}`}>#{c.id} “{c.name}”</Link> is paused
          {c.status_reason ? `: ${c.status_reason}` : ""}. Its trials wait until a scientist or an admin resumes it from
          its campaign page.
        </p>
      ))}
      {!waiting && (
        <Empty title={`No trial is waiting for ${robotName}.`}>
          {latest === undefined ? (
            <>
              No campaign uses {robotName} yet: a scientist hands a finished simulated campaign off to it (the campaign
              page's “Hand off to a real robot”).
            </>
          ) : latest.status === "finished" ? (
            <>
              Its latest campaign, <Link to={`/campaigns/${latest.id}`}>#{latest.id} “{latest.name}”</Link>, finished
              ({latest.iteration} of {latest.n_iter} iterations). A scientist starts the next one.
            </>
          ) : latest.status === "draft" ? (
            <>
              Campaign <Link to={`/campaigns/${latest.id}`}>#{latest.id} “{latest.name}”</Link> is a draft: a scientist or
              an admin starts it.
            </>
          ) : latest.status === "cancelled" ? (
            <>
              Its latest campaign, <Link to={`/campaigns/${latest.id}`}>#{latest.id} “{latest.name}”</Link>, was
              cancelled.
            </>
          ) : latest.status === "paused" ? (
            "Resume the paused campaign above to carry on."
          ) : (
            "A running real-robot campaign puts its trials here, one at a time."
          )}
        </Empty>
      )}
    </>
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
        <Timer durationS={trial.task.duration_s} />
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
  done: Submission | null;
  trial: OperatorTrial;
  correcting: boolean;
  onCorrect: () => void;
  onCancel: () => void;
  onCorrected: (done: Submission) => void;
}) {
  const { done, trial, correcting } = props;
  const canCorrect = trial.status === "scored" || trial.status === "succeeded";
  return (
    <section className="card op-card op-last" aria-label="Last entry">
      {done ? (
        <p role="status">
          {done.message}
          {done.iteration_closed && " Next: the new iteration's first trial."}
        </p>
      ) : (
        <p>
          Last scored: <Link to={`/trials/${trial.id}`}>trial {trial.id}</Link> (iteration {trial.iteration}, policy{" "}
          {trial.position}), fitness {trial.fitness?.toFixed(2) ?? "–"}.
        </p>
      )}
      {canCorrect && !correcting && (
        <button type="button" className="op-button" onClick={props.onCorrect}>
          Correct trial {trial.id}
        </button>
      )}
      {correcting && <ScoreForm trial={trial} mode="correct" onDone={props.onCorrected} onCancel={props.onCancel} />}
      <AuditTrail scores={trial.scores} trialStatus={trial.status} />
    </section>
  );
}
