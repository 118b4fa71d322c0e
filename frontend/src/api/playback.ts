/** URLs of viser's shipped client playing a trial's (or several trials') .viser file. */
import { getToken } from "./client";
import type { Camera } from "../components/CameraSelect";

/** viser's client fetches the file without headers, so the token rides along as a query parameter. */
function withToken(path: string, query: Record<string, string>): string {
  const params = new URLSearchParams(query);
  const token = getToken();
  if (token) params.set("token", token);
  return `${path}?${params.toString()}`;
}

export function trialPlaybackUrl(trialId: number, camera: Camera = "follow"): string {
  const file = withToken(`/api/trials/${trialId}/playback.viser`, { camera });
  return `/viser/?playbackPath=${encodeURIComponent(file)}`;
}

/** Up to four trials on one timeline: overlaid (offset 0) or side by side offsetM apart. */
export function comparePlaybackUrl(trialIds: number[], offsetM: number): string {
  const file = withToken("/api/playback/compare.viser", { trial_ids: trialIds.join(","), offset_m: String(offsetM) });
  return `/viser/?playbackPath=${encodeURIComponent(file)}`;
}
