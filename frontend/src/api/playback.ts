/** Links of viser's shipped client playing a trial's (or several trials') .viser file.
 *
 * viser's client fetches the file without headers, so the file's URL carries a token: never the
 * log-in token, but a short-lived one from POST /api/playback/links that opens that one file. */
import { useQuery } from "@tanstack/react-query";
import { api, unwrap } from "./client";
import { queryKeys } from "./queryKeys";
import type { Camera } from "../components/CameraSelect";

/** Refresh a link well before its token expires (the server's default lifetime is 10 minutes). */
const LINK_STALE_MS = 4 * 60_000;

export interface PlaybackRequest {
  trialIds: number[];
  camera?: Camera;
  offsetM?: number;
}

/** A fresh viewer URL (``/viser/?playbackPath=...``) for one trial or up to four on one timeline. */
export async function fetchPlaybackUrl({ trialIds, camera, offsetM = 0 }: PlaybackRequest): Promise<string> {
  const body = { trial_ids: trialIds, offset_m: offsetM, ...(camera ? { camera } : {}) };
  return unwrap(await api.POST("/api/playback/links", { body })).viewer_url;
}

/** The viewer URL of a playback, fetched once per request (and again when it grows stale);
 * undefined until it comes, or while ``enabled`` is false (nothing to play yet). */
export function usePlaybackUrl(request: PlaybackRequest, enabled = true): string | undefined {
  const { trialIds, camera, offsetM = 0 } = request;
  const query = useQuery({
    queryKey: queryKeys.playbackLink(trialIds, camera ?? null, offsetM),
    queryFn: () => fetchPlaybackUrl(request),
    enabled,
    staleTime: LINK_STALE_MS,
    refetchOnWindowFocus: false,
  });
  return query.data;
}

/** Opens a playback full screen with a link fetched at the click (a shown link may have expired). */
export function openPlayback(request: PlaybackRequest): void {
  const opened = window.open("about:blank", "_blank");
  if (opened === null) return;
  opened.opener = null;
  fetchPlaybackUrl(request).then(
    (url) => opened.location.replace(url),
    () => opened.close(),
  );
}
