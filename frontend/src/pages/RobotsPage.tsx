/** The real robots: register one, edit its notes, retire it (and bring it back). */
import { useState } from "react";
import { Link } from "react-router-dom";
import { useRegisterRobot, useRobots, useUpdateRobot } from "../api/queries";
import type { components } from "../api/schema";
import { can, useSession } from "../auth";
import { ActionForm, problem } from "../components/forms";
import { fmtDate } from "../components/format";
import { Empty, QueryView } from "../components/States";
import { twinSeed } from "../transforms/twin";

type Robot = components["schemas"]["RobotOut"];

export function RobotsPage() {
  const robots = useRobots();
  const { me } = useSession();
  const steer = can.steer(me?.role);
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <h1>Robots</h1>
          <div className="sub">
            The real robots of the lab, and simulated twins of the NAO. A real-robot campaign names one; its operator scores its trials.
          </div>
        </div>
      </div>
      {steer && <RegisterRobot />}
      <QueryView query={robots} what="the robots">
        {(rows) =>
          rows.length === 0 ? (
            <Empty title="No robot is registered yet.">
              {steer ? "Register one above; then hand a finished simulated campaign off to it from the campaign's page." : "A scientist registers robots."}
            </Empty>
          ) : (
            <div className="table-wrap">
              <table data-testid="robot-table">
                <thead>
                  <tr>
                    <th className="num">Id</th>
                    <th>Name</th>
                    <th>Notes</th>
                    <th>Registered</th>
                    <th>State</th>
                    {steer && <th aria-label="actions" />}
                  </tr>
                </thead>
                <tbody>
                  {rows.map((robot) => (
                    <RobotRow key={robot.id} robot={robot} steer={steer} />
                  ))}
                </tbody>
              </table>
            </div>
          )
        }
      </QueryView>
    </section>
  );
}

function RegisterRobot() {
  const register = useRegisterRobot();
  const [name, setName] = useState("");
  const [notes, setNotes] = useState("");
  const [twin, setTwin] = useState(false);
  const [seed, setSeed] = useState("");
  const [asymmetric, setAsymmetric] = useState(true);
  const twinBody = twin ? { seed: twinSeed(seed) ?? -1, asymmetric } : null;
  return (
    <ActionForm label="Register a robot" heading submit="Register robot" mutation={register} variables={{ name: name.trim(), notes, twin: twinBody }}
      check={() =>
        name.trim() === ""
          ? "Enter the robot's name (as written on it, e.g. Nao-34)."
          : twin && twinSeed(seed) === null
            ? "Enter the twin's seed: a whole number from 0 (the same seed, the same twin)."
            : null
      }
      done={(robot) => {
        setName("");
        setNotes("");
        setTwin(false);
        setSeed("");
        return `Registered ${robot.name} (robot ${robot.id}${robot.twin ? ", a simulated twin" : ""}).`;
      }}>
      <label>
        Name
        <input name="robot-name" value={name} onChange={(e) => setName(e.target.value)} placeholder="Nao-34" maxLength={64} />
      </label>
      <label>
        Notes
        <input name="robot-notes" value={notes} onChange={(e) => setNotes(e.target.value)} placeholder="left knee replaced in May" />
      </label>
      <label>
        <input type="checkbox" name="robot-twin" checked={twin} onChange={(e) => setTwin(e.target.checked)} /> Simulated twin
      </label>
      {twin && (
        <>
          <label>
            Twin seed
            <input name="twin-seed" inputMode="numeric" value={seed} onChange={(e) => setSeed(e.target.value)} placeholder="34" />
          </label>
          <label>
            <input type="checkbox" name="twin-asymmetric" checked={asymmetric} onChange={(e) => setAsymmetric(e.target.checked)} /> Left and
            right legs drawn apart (asymmetric)
          </label>
        </>
      )}
    </ActionForm>
  );
}

function RobotRow({ robot, steer }: { robot: Robot; steer: boolean }) {
  const [editing, setEditing] = useState(false);
  const [notes, setNotes] = useState(robot.notes);
  const update = useUpdateRobot(robot.id);
  const save = (body: { notes?: string; retired?: boolean }) => update.mutate(body, { onSuccess: () => setEditing(false) });
  const retired = robot.retired_at !== null;
  return (
    <tr data-robot-id={robot.id} className={retired ? "muted" : ""}>
      <td className="num">{robot.id}</td>
      <td>
        <strong>{robot.name}</strong>
        {robot.twin && (
          <>
            {" "}
            <span className="badge" data-testid="twin-mark" title="a simulated twin of the NAO (docs/real-robot.md, Twins)">
              twin: results are simulated
            </span>
          </>
        )}
      </td>
      <td className="wrap">
        {editing ? (
          <span className="toolbar">
            <input aria-label={`notes of ${robot.name}`} value={notes} onChange={(e) => setNotes(e.target.value)} />
            <button type="button" className="primary" onClick={() => save({ notes })}>
              Save
            </button>
            <button type="button" onClick={() => setEditing(false)}>
              Cancel
            </button>
          </span>
        ) : (
          robot.notes || <span className="muted">–</span>
        )}
        {update.error && <div className="field-error">{problem(update.error)}</div>}
      </td>
      <td>{fmtDate(robot.created_at)}</td>
      <td>{retired ? `retired ${fmtDate(robot.retired_at)}` : <Link to={`/operator/robots/${robot.id}`}>in service</Link>}</td>
      {steer && (
        <td className="toolbar">
          {!editing && (
            <button type="button" onClick={() => setEditing(true)}>
              Edit notes
            </button>
          )}
          <button type="button" className={retired ? "" : "danger"} onClick={() => save({ retired: !retired })}>
            {retired ? "Return to service" : "Retire"}
          </button>
        </td>
      )}
    </tr>
  );
}
