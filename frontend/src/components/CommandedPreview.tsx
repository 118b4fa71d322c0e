/** A real-robot trial's commanded gait in viser: the open-loop joint targets replayed along the
 * intended path, so the operator can look before running it on the robot. */
import { useState } from "react";
import { openPlayback, usePlaybackUrl } from "../api/playback";
import { CameraSelect, type Camera } from "./CameraSelect";
import { ViserFrame } from "./ViserFrame";

export const COMMANDED_LABEL = "Commanded gait (kinematic preview, no physics)";

export function CommandedPreview({ trialId }: { trialId: number }) {
  const [camera, setCamera] = useState<Camera>("follow");
  const playback = { trialIds: [trialId], camera };
  const src = usePlaybackUrl(playback);
  return (
    <section className="card commanded" id="playback" aria-label={COMMANDED_LABEL}>
      <div className="page-head">
        <h2>{COMMANDED_LABEL}</h2>
        <div className="toolbar">
          <CameraSelect value={camera} onChange={setCamera} />
          <a className="button" href={src} target="_blank" rel="noreferrer" onClick={(e) => { e.preventDefault(); openPlayback(playback); }}>Open full screen</a>
        </div>
      </div>
      <p className="muted">
        The parameter set's joint targets played open loop along the task's path: no contacts, no falls. What the robot
        really does is what the operator measures.
      </p>
      <ViserFrame title={`commanded gait of trial ${trialId}`} src={src} testId="commanded-frame" />
    </section>
  );
}
