/** The playback camera: one that follows the robot, or a free orbit. */
export type Camera = "follow" | "free";

export function CameraSelect({ value, onChange }: { value: Camera; onChange: (camera: Camera) => void }) {
  return (
    <label>Camera{" "}
      <select value={value} onChange={(e) => onChange(e.target.value as Camera)}>
        <option value="follow">follow the robot</option>
        <option value="free">free</option>
      </select>
    </label>
  );
}
