/** Step 1: the trial's parameter set to load on the robot, as a person types it, with the values
 * changed since the robot's last run marked; a copy button and the JSON file (every digit) that a
 * robot-side script loads. */
import { useState } from "react";
import { download } from "../api/client";
import { setToLoad } from "../transforms/loadSet";
import type { LoadedSet, OperatorTrial } from "./api";
import { ParameterName } from "../components/ParameterName";

export function parameterFile(trial: OperatorTrial) {
  return {
    format: "stridelab.parameters/1",
    trial_id: trial.id,
    campaign_id: trial.campaign_id,
    robot: trial.robot_name,
    task: trial.task,
    parameters: trial.parameters,
  };
}

export function ParameterSet({ trial, onRobot }: { trial: OperatorTrial; onRobot: LoadedSet | null }) {
  const [copied, setCopied] = useState<string | null>(null);
  const rows = setToLoad(trial.parameters, onRobot?.parameters ?? null);
  const changed = rows.filter((r) => r.changed);
  const since =
    onRobot === null
      ? null
      : `trial ${onRobot.trial_id}${onRobot.campaign_id !== trial.campaign_id ? ` (campaign #${onRobot.campaign_id})` : ""}`;
  const text = JSON.stringify(parameterFile(trial), null, 2);
  async function copy() {
    try {
      await navigator.clipboard.writeText(text);
      setCopied("Copied.");
    } catch {
      setCopied("The browser refused the clipboard: use the download instead.");
    }
  }
  return (
    <section className="card op-card op-step" aria-label="Step 1: load the set">
      <h2>1. Load trial {trial.id}'s set on the robot</h2>
      <p className="op-changes" data-testid="set-changes">
        {since === null
          ? "The robot's first run: load every value."
          : changed.length === 0
            ? `The same set as ${since}, the robot's last run: nothing to change.`
            : `${changed.length} of ${rows.length} values changed since ${since}, the robot's last run (marked).`}
      </p>
      <table className="op-params" data-testid="set-to-load">
        <tbody>
          {rows.map((row) => (
            <tr key={row.name} data-parameter={row.name} data-changed={row.changed} className={row.changed ? "op-changed" : undefined}>
              <th scope="row"><ParameterName name={row.name} /></th>
              <td className="op-value">
                {row.shown}
                {row.changed && <span className="op-was"> changed{row.before !== null ? `, was ${row.before}` : ""}</span>}
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      <div className="op-row">
        <button type="button" className="op-button" onClick={() => void copy()}>
          Copy parameters
        </button>
        <button
          type="button"
          className="op-button"
          onClick={() =>
            void download(`/api/operator/trials/${trial.id}/parameters.json`, `trial-${trial.id}-parameters.json`)
          }
        >
          Download JSON
        </button>
      </div>
      {copied && <p className="muted" role="status">{copied}</p>}
    </section>
  );
}
