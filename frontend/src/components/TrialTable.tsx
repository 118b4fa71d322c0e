/** Trials with their status and fitness, and the columns that fit the campaign: a simulated walk's
 * metrics and playback, or a real trial's operator entry (distance, stability, fell, who, when);
 * optionally each parameter's value. A click on a column's header sorts by it (again: the other
 * way); the sort is the table's own, or the page's (kept in its URL). */
import { useState, type ReactNode } from "react";
import { Link } from "react-router-dom";
import { realMetrics, simMetrics } from "../api/adapters";
import type { Campaign, Trial } from "../api/types";
import { DEFAULT_SORT, nextSort, sortTrials, type SortKey, type TrialSort } from "../transforms/trialTable";
import { StatusBadge } from "./bits";
import { fmt, fmtDate } from "./format";
import { ParameterName } from "./ParameterName";

/** "yes (at 3.2 s)" when the simulator timed the fall, "yes" when it did not, "no", or "–" before a result. */
export function fellText(trial: Trial): string {
  if (!trial.metrics) return "–";
  if (!trial.metrics.fell) return "no";
  const at = simMetrics(trial)?.fall_time_s ?? null;
  return at === null ? "yes" : `yes (${fmt(at, 1)} s)`;
}

/** A column header that sorts the table by `column` (aria-sort says how it is sorted now). */
function SortHeader({ column, sort, onSort, num = false, title, children }: {
  column: SortKey;
  sort: TrialSort;
  onSort: (sort: TrialSort) => void;
  num?: boolean;
  title?: string;
  children: ReactNode;
}) {
  const active = sort.key === column;
  return (
    <th className={num ? "num" : undefined} title={title} aria-sort={active ? (sort.descending ? "descending" : "ascending") : "none"} data-sort-key={column}>
      <button type="button" className="sort" onClick={() => onSort(nextSort(sort, column))}>
        {children}
        <span aria-hidden className="sort-mark">{active ? (sort.descending ? "▼" : "▲") : ""}</span>
      </button>
    </th>
  );
}

export function TrialTable({
  trials,
  best,
  kind = "simulated",
  testId = "trial-table",
  parameters = NO_PARAMETERS,
  initialSort = DEFAULT_SORT,
  sort: pageSort,
  onSort: setPageSort,
}: {
  trials: Trial[];
  best?: number | null;
  kind?: Campaign["robot_kind"];
  testId?: string;
  /** Parameters shown as columns of their own (their values). */
  parameters?: string[];
  /** The table's own first sort (when the page does not hold it). */
  initialSort?: TrialSort;
  /** The page's sort, with `onSort`: the trials come sorted already. */
  sort?: TrialSort;
  onSort?: (sort: TrialSort) => void;
}) {
  const real = kind === "real";
  const [ownSort, setOwnSort] = useState(initialSort);
  const sort = pageSort ?? ownSort;
  const onSort = setPageSort ?? setOwnSort;
  const rows = pageSort ? trials : sortTrials(trials, sort);
  const header = { sort, onSort };
  return (
    <div className="table-wrap">
      <table data-testid={testId} className="trial-table">
        <thead>
          <tr>
            <SortHeader column="id" {...header}>Trial</SortHeader>
            <th className="num">Run</th>
            <SortHeader column="iteration" num {...header}>Iteration</SortHeader>
            <SortHeader column="policy" num {...header}>Policy</SortHeader>
            <SortHeader column="status" {...header}>Status</SortHeader>
            {!real && <th className="num">Attempts</th>}
            <SortHeader column="fitness" num {...header}>Fitness</SortHeader>
            {real ? (
              <>
                <SortHeader column="distance" num title="measured by the operator" {...header}>Distance (m)</SortHeader>
                <th className="num">Stability</th>
                <SortHeader column="fell" {...header}>Fell</SortHeader>
                <th>Operator</th>
                <th>Scored</th>
                <th>Note</th>
              </>
            ) : (
              <>
                <SortHeader column="distance" num title="distance walked along the path (m)" {...header}>d_re (m)</SortHeader>
                <th className="num" title="final distance from the path (m)">e (m)</th>
                <th className="num">L</th>
                <th className="num">P</th>
                <SortHeader column="fell" {...header}>Fell</SortHeader>
                <th>Playback</th>
              </>
            )}
            {parameters.map((name) => (
              <SortHeader key={name} column={`p:${name}`} num {...header}><ParameterName name={name} /></SortHeader>
            ))}
          </tr>
        </thead>
        <tbody>
          {rows.map((t) => {
            const sim = simMetrics(t);
            const entry = realMetrics(t);
            return (
            <tr key={t.id} data-purpose={t.purpose} data-trial-id={t.id}
              className={[best !== undefined && t.fitness !== null && t.fitness === best && t.purpose !== "rewalk" ? "highlight" : "", t.purpose === "rewalk" ? "rewalk" : ""].join(" ").trim()}>
              <td><Link to={`/trials/${t.id}`}>#{t.id}</Link></td>
              <td className="num">{t.run_key}</td>
              <td className="num">{t.iteration}</td>
              <td className="num">{t.purpose === "rewalk" ? <span title={`X^${t.iteration} itself on a held-out seed, counted apart from the experiments`}>re-walk {t.policy_index}</span> : t.policy_index}</td>
              <td><StatusBadge status={t.status} />{t.error && <span className="muted" title={t.error}> ⚠</span>}</td>
              {!real && <td className="num">{t.attempts}</td>}
              <td className="num">{fmt(t.fitness)}</td>
              {real ? (
                <>
                  <td className="num">{fmt(entry?.distance_m, 2)}</td>
                  <td className="num">{entry?.stability ?? "–"}</td>
                  <td>{fellText(t)}</td>
                  <td>{entry?.operator || "–"}</td>
                  <td>{fmtDate(entry?.scored_at)}</td>
                  <td className="wrap">{entry?.note ?? ""}</td>
                </>
              ) : (
                <>
                  <td className="num">{fmt(sim?.d_re_m)}</td>
                  <td className="num">{fmt(sim?.e_m)}</td>
                  <td className="num">{fmt(sim?.L)}</td>
                  <td className="num">{fmt(sim?.P)}</td>
                  <td>{fellText(t)}</td>
                  <td>{t.status === "succeeded" ? <Link to={`/trials/${t.id}#playback`}>▶ 3D</Link> : "–"}</td>
                </>
              )}
              {parameters.map((name) => <td key={name} className="num" data-parameter={name}>{fmt(t.values[name], 4)}</td>)}
            </tr>
            );
          })}
        </tbody>
      </table>
    </div>
  );
}
const NO_PARAMETERS: string[] = [];
