/** The operator's place beside the field: pick a robot, then run and score its trials one at a time. */
import { useEffect, useRef, useState, type Ref } from "react";
import { Link, Route, Routes, useParams } from "react-router-dom";
import { StatusBadge, TwinBadge, TwinNotice } from "../components/bits";
import { CommandedPreview } from "../components/CommandedPreview";
import { Empty, Loading, QueryView } from "../components/States";
import { AuditTrail } from "./AuditTrail";
import {
  useOperatorTrial,
  useRobotQueue,
  useRobotQueues,
  type LoadedSet,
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
                    {row.robot.twin && <TwinBadge />}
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
  // Each answer scrolls to itself, with the next step right below it; it stays until the next one.
  const [answers, setAnswers] = useState(0);
  const answerRef = useRef<HTMLElement>(null);
  useEffect(() => {
    if (answers > 0) answerRef.current?.scrollIntoView({ block: "start" });
  }, [answers]);
  const answered = (done: Submission) => {
    setLast(done);
    setCorrecting(false);
    setAnswers((n) => n + 1);
  };
  // The trial to correct: the one just entered, or after a reload the robot's last scored one.
  const lastId = last?.trial.id ?? queue.data?.last_trial?.id ?? null;
  const lastTrial = useOperatorTrial(lastId);
  return (
    <section className="page op-page">
      <p className="op-back">
        <Link to="/operator">← All robots</Link>
      </p>
      <QueryView query={queue} what="the robot's queue">
        {({ robot, waiting, next_trial: trial, campaigns, last_trial, on_robot }) => {
          const shown = lastTrial.data ?? last?.trial ?? last_trial;
          // An answer given here always shows; after a reload, only a last entry of the campaign at hand.
          const atHand = trial?.campaign_id ?? campaigns[0]?.id;
          const showLast = shown && (last?.trial.id === shown.id || shown.campaign_id === atHand);
          // The trial just entered stays in the cache until the queue is read again: not shown as next.
          const next = trial !== null && last?.trial.id !== trial.id ? trial : null;
          return (
            <>
              <h1>{robot.name}</h1>
              {robot.twin && (
                <TwinNotice>
                  This robot is a simulated twin of the NAO: each of its trials is walked in the simulator by the emulated
                  operator, and the distance and stability entered are measured there, not on a robot.
                </TwinNotice>
              )}
              <CampaignNotices campaigns={campaigns} robotName={robot.name} waiting={trial !== null} />
              {shown && showLast && (
                <LastEntry
                  ref={answerRef}
                  done={last?.trial.id === shown.id ? last : null}
                  trial={shown}
                  next={next}
                  campaign={campaigns.find((c) => c.id === shown.campaign_id)}
                  correcting={correcting}
                  onCorrect={() => setCorrecting(true)}
                  onCancel={() => setCorrecting(false)}
                  onCorrected={answered}
                />
              )}
              {next !== null ? (
                <TrialPanel key={next.id} trial={next} waiting={waiting} onRobot={on_robot} onDone={answered} />
              ) : (
                trial !== null && <Loading what="the next trial" />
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

function TrialPanel(props: { trial: OperatorTrial; waiting: number; onRobot: LoadedSet | null; onDone: (d: Submission) => void }) {
  const { trial, waiting } = props;
  return (
    <div className="op-trial">
      <section className="card op-card op-head" aria-label="Trial">
        <h2>
          Trial {trial.id} <StatusBadge status={trial.status} />
        </h2>
        <p className="op-where">
          {trial.campaign_name} (#{trial.campaign_id}): iteration {trial.iteration} of {trial.n_iter}, policy {trial.position} of{" "}
          {trial.n_policies}
          {trial.proposal > 0 && ` (run again, attempt ${trial.proposal + 1})`}; {waiting} waiting
        </p>
        {trial.stale && (
          <p className="notice" role="alert">
            This trial has waited since {new Date(trial.waiting_since).toLocaleTimeString()}: past the lab's limit.
          </p>
        )}
      </section>
      <div className="op-steps">
        <ParameterSet trial={trial} onRobot={props.onRobot} />
        <div className="op-steps-after">
          <section className="card op-card op-step" aria-label="Step 2: walk">
            <h2>2. Start the walk</h2>
            <p className="op-task">{trial.task_text}</p>
            <Timer durationS={trial.task.duration_s} />
          </section>
          <ScoreForm trial={trial} mode="score" onDone={props.onDone} />
        </div>
      </div>
      <div className="op-wide">
        <CommandedPreview trialId={trial.id} />
      </div>
    </div>
  );
}

/** The answer to the latest entry (or after a reload the last one scored): what it did, what comes
 * next or that the campaign is finished, and the correction of that trial. */
function LastEntry(props: {
  ref: Ref<HTMLElement>;
  done: Submission | null;
  trial: OperatorTrial;
  next: OperatorTrial | null;
  campaign: RobotCampaign | undefined;
  correcting: boolean;
  onCorrect: () => void;
  onCancel: () => void;
  onCorrected: (done: Submission) => void;
}) {
  const { done, trial, next, campaign, correcting } = props;
  const canCorrect = trial.status === "scored" || trial.status === "succeeded";
  return (
    <section ref={props.ref} className="card op-card op-last" aria-label="Last entry">
      {done ? (
        <p role="status" className="op-answer">
          <strong>{done.message}.</strong>{" "}
          <WhatNext done={done} next={next} campaign={campaign} />
        </p>
      ) : (
        <p className="op-answer">
          Last scored: <Link to={`/trials/${trial.id}`}>trial {trial.id}</Link> of campaign #{trial.campaign_id} (iteration{" "}
          {trial.iteration}, policy {trial.position}), fitness {trial.fitness?.toFixed(2) ?? "–"}.
        </p>
      )}
      <div className="op-row op-last-actions">
        {canCorrect && !correcting && (
          <button type="button" className="op-button" onClick={props.onCorrect}>
            Correct trial {trial.id} of campaign #{trial.campaign_id}
          </button>
        )}
        <AuditTrail scores={trial.scores} trialStatus={trial.status} />
      </div>
      {correcting && <ScoreForm trial={trial} mode="correct" onDone={props.onCorrected} onCancel={props.onCancel} />}
    </section>
  );
}

/** After an answer: the next trial below, or the campaign's end (never a next step it does not have). */
function WhatNext({ done, next, campaign }: { done: Submission; next: OperatorTrial | null; campaign: RobotCampaign | undefined }) {
  if (done.effect === "corrected" || done.effect === "recorded_only")
    return next ? <>The next trial, {next.id}, is still below.</> : null;
  if (campaign?.status === "finished")
    return (
      <>
        Campaign #{campaign.id} is finished: all {campaign.n_iter} iterations are scored, nothing more to run for it.
      </>
    );
  if (next === null) return done.next_trial_id === null ? null : <>Loading the next trial…</>;
  const where = next.campaign_id !== done.trial.campaign_id ? ` of campaign #${next.campaign_id}` : "";
  const what = done.effect === "invalidated" ? "the same set again" : done.iteration_closed ? `iteration ${next.iteration}'s first trial` : `policy ${next.position} of ${next.n_policies}`;
  return (
    <>
      Next, below: trial {next.id}{where}, {what}.
    </>
  );
}
