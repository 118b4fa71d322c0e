/** Step 2's stopwatch against the task's duration: at the walk's end it says so in words (an
 * alert), sounds a short tone and vibrates where the tablet can, and keeps counting until Stop. */
import { useEffect, useRef, useState } from "react";

type State = "idle" | "running" | "over" | "stopped";

/** A short tone; a tablet without sound (or a browser that refuses it) simply stays silent. */
function signal(audio: AudioContext | null): void {
  navigator.vibrate?.([300, 150, 300]);
  if (!audio) return;
  try {
    const tone = audio.createOscillator();
    tone.frequency.value = 880;
    tone.connect(audio.destination);
    tone.start();
    tone.stop(audio.currentTime + 0.4);
  } catch {
    // no sound: the alert in words remains
  }
}

export function Timer({ durationS }: { durationS: number }) {
  const [startedAt, setStartedAt] = useState<number | null>(null);
  const [elapsedS, setElapsedS] = useState(0);
  const [stopped, setStopped] = useState(false);
  const audio = useRef<AudioContext | null>(null);
  const signalled = useRef(false);
  useEffect(() => {
    if (startedAt === null) return;
    const tick = setInterval(() => setElapsedS((performance.now() - startedAt) / 1000), 100);
    return () => clearInterval(tick);
  }, [startedAt]);
  const over = elapsedS >= durationS;
  const state: State = startedAt !== null ? (over ? "over" : "running") : stopped ? "stopped" : "idle";
  useEffect(() => {
    if (state === "over" && !signalled.current) {
      signalled.current = true;
      signal(audio.current);
    }
  }, [state]);
  useEffect(() => () => void audio.current?.close(), []);

  function toggle() {
    if (startedAt !== null) {
      setStartedAt(null);
      setStopped(true);
      return;
    }
    try {
      audio.current ??= new AudioContext(); // made at the click: browsers allow sound after a gesture
    } catch {
      audio.current = null;
    }
    signalled.current = false;
    setStopped(false);
    setElapsedS(0);
    setStartedAt(performance.now());
  }

  return (
    <div className="op-timer" aria-label="Timer" data-state={state}>
      <span className={`op-clock${over ? " op-clock-over" : ""}`} role="timer">
        {elapsedS.toFixed(1)} s <span className="muted">/ {durationS} s</span>
      </span>
      <button type="button" className={`op-button ${startedAt !== null ? "danger" : "primary"}`} onClick={toggle}>
        {startedAt !== null ? "Stop" : "Start"}
      </button>
      {state === "over" && (
        <p className="op-time-up" role="alert">
          Time is up: {durationS} s. Stop the robot and measure the distance.
        </p>
      )}
      {state === "stopped" && (
        <p className="muted" role="status">
          Stopped at {elapsedS.toFixed(1)} s{over ? ` (${(elapsedS - durationS).toFixed(1)} s past the walk's ${durationS} s)` : ` of ${durationS} s`}.
        </p>
      )}
    </div>
  );
}
