/** A start/stop stopwatch against the task's duration, to time the walk beside the robot. */
import { useEffect, useState } from "react";

export function Timer({ durationS }: { durationS: number }) {
  const [startedAt, setStartedAt] = useState<number | null>(null);
  const [elapsedS, setElapsedS] = useState(0);
  useEffect(() => {
    if (startedAt === null) return;
    const tick = setInterval(() => setElapsedS((performance.now() - startedAt) / 1000), 100);
    return () => clearInterval(tick);
  }, [startedAt]);
  const running = startedAt !== null;
  const over = elapsedS >= durationS;
  return (
    <div className="op-timer" aria-label="Timer">
      <span className={`op-clock${over ? " op-clock-over" : ""}`} role="timer">
        {elapsedS.toFixed(1)} s <span className="muted">/ {durationS} s</span>
      </span>
      <button
        type="button"
        className={`op-button ${running ? "danger" : "primary"}`}
        onClick={() => {
          if (running) setStartedAt(null);
          else {
            setElapsedS(0);
            setStartedAt(performance.now());
          }
        }}
      >
        {running ? "Stop" : "Start"}
      </button>
    </div>
  );
}
