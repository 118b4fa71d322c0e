/** The campaign list's filters, search and sort (pure, so the URL can hold them). */
import type { Campaign } from "../api/types";

/** What the list reads of a campaign; best_fitness (the best set's) is null without re-walks. */
export type ListedCampaign = Pick<Campaign, "id" | "name" | "status" | "algorithm" | "best_fitness" | "best_walk_fitness">;

/** What "best" sorts by: the best set's re-walked F, else (no re-walks) the best single walk. */
export function bestOf(campaign: ListedCampaign): number | null {
  return campaign.best_fitness ?? campaign.best_walk_fitness;
}

export type Sort = "newest" | "oldest" | "best" | "name";

export interface ListFilter {
  q: string;
  status: string; // "" for any
  algorithm: string; // "" for any
  sort: Sort;
  /** also the archived campaigns (the server leaves them out otherwise) */
  archived: boolean;
}

export const NO_FILTER: ListFilter = { q: "", status: "", algorithm: "", sort: "newest", archived: false };

/** A search matches the name (case-insensitive, every word) or the id ("12" or "#12"). */
function matches(campaign: ListedCampaign, q: string): boolean {
  const words = q.toLowerCase().split(/\s+/).filter(Boolean);
  const name = campaign.name.toLowerCase();
  return words.every((w) => name.includes(w) || w.replace(/^#/, "") === String(campaign.id));
}

export function filterCampaigns<T extends ListedCampaign>(list: readonly T[], filter: ListFilter): T[] {
  const kept = list.filter(
    (c) =>
      (filter.status === "" || c.status === filter.status) &&
      (filter.algorithm === "" || c.algorithm === filter.algorithm) &&
      matches(c, filter.q),
  );
  const by: Record<Sort, (a: T, b: T) => number> = {
    newest: (a, b) => b.id - a.id,
    oldest: (a, b) => a.id - b.id,
    best: (a, b) => (bestOf(b) ?? -Infinity) - (bestOf(a) ?? -Infinity) || b.id - a.id,
    name: (a, b) => a.name.localeCompare(b.name) || a.id - b.id,
  };
  return [...kept].sort(by[filter.sort]);
}

export function filterFromParams(params: URLSearchParams): ListFilter {
  const sort = params.get("sort");
  return {
    q: params.get("q") ?? "",
    status: params.get("status") ?? "",
    algorithm: params.get("algorithm") ?? "",
    sort: sort === "oldest" || sort === "best" || sort === "name" ? sort : "newest",
    archived: params.get("archived") === "1",
  };
}

export function paramsFromFilter(filter: ListFilter): Record<string, string> {
  const out: Record<string, string> = {};
  if (filter.q) out.q = filter.q;
  if (filter.status) out.status = filter.status;
  if (filter.algorithm) out.algorithm = filter.algorithm;
  if (filter.sort !== "newest") out.sort = filter.sort;
  if (filter.archived) out.archived = "1";
  return out;
}
