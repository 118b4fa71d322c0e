/** The live events of one campaign, or of all: applied to the react-query cache. */
import { useQueryClient } from "@tanstack/react-query";
import { useEffect, useRef, useState } from "react";
import { parseLiveEvent, type LiveEvent } from "../../transforms/liveEvents";
import { followEvents, type LiveState } from "../live";
import { LiveCache } from "../liveCache";
import { queryKeys } from "../queryKeys";

const REFRESH_MS = 400;
/** A burst of events (one per trial) is applied together, at most this often. */
const APPLY_MS = 250;

/**
 * Follows the server's live events (of one campaign, or of all with null) and brings the cache up
 * to date; returns the connection state for a "live" dot. A campaign's events are applied to what
 * the page holds (LiveCache); the campaign list is refetched, at most every REFRESH_MS. `after`:
 * follow the events after this id (a list's lastEventId), none yet (null: wait for it), or from
 * now (undefined). A reconnect resumes after the last event seen.
 */
export function useLive(campaignId: number | null, after?: number | null): LiveState {
  const client = useQueryClient();
  const [state, setState] = useState<LiveState>("connecting");
  // The first cursor of this campaign: a later refetch's lastEventId must not restart the stream.
  const start = useRef({ campaignId, after });
  if (start.current.campaignId !== campaignId || start.current.after === null) start.current = { campaignId, after };
  const waiting = start.current.after === null;
  useEffect(() => {
    if (waiting) return;
    const abort = new AbortController();
    const url = campaignId === null ? "/api/events" : `/api/campaigns/${campaignId}/events`;
    const cache = campaignId === null ? null : new LiveCache(client, campaignId);
    let batch: LiveEvent[] = [];
    let timer: ReturnType<typeof setTimeout> | null = null;
    const flush = () => {
      timer = null;
      const events = batch.splice(0);
      if (cache) cache.apply(events);
      else void client.invalidateQueries({ queryKey: queryKeys.campaigns });
    };
    void followEvents(
      url,
      start.current.after ?? null,
      (event) => {
        const parsed = parseLiveEvent(event);
        if (!parsed) return;
        batch.push(parsed);
        timer ??= setTimeout(flush, cache ? APPLY_MS : REFRESH_MS);
      },
      setState,
      abort.signal,
    );
    return () => {
      abort.abort();
      if (timer) clearTimeout(timer);
      cache?.close();
      batch = [];
    };
  }, [campaignId, client, waiting]);
  return state;
}
