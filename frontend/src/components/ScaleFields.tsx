/** A real campaign's scoring scale (the spec's ``real``), as the create form and the hand-off set it. */
import { SCALE_PATHS, type Scalars } from "../transforms/specForm";
import { NumberInput } from "./NumberInput";

const LABELS: Record<(typeof SCALE_PATHS)[number], [label: string, hint: string]> = {
  "real.stability_min": ["Stability scale from", "the lowest mark"],
  "real.stability_max": ["Stability scale to", "the highest mark"],
  "real.stability_step": ["Stability step", "0.5: 7 or 7.5, not 7.3; empty: any value"],
  "real.distance_weight_per_m": ["Weight per metre walked", "w_d"],
  "real.stability_weight": ["Weight per stability point", "w_s"],
  "real.fall_penalty": ["Fall penalty", "subtracted after a fall"],
  "real.max_distance_m": ["Largest distance (m)", "a longer one is refused as implausible"],
};

export function ScaleFields({ values, errors, onChange }: {
  values: Scalars;
  errors: Record<string, string>;
  onChange: (path: string, text: string) => void;
}) {
  return (
    <fieldset>
      <legend>Scoring on the real robot: F = w_d · distance + w_s · stability − penalty · fell</legend>
      <div className="form-grid">
        {SCALE_PATHS.map((path) => (
          <label key={path} data-field={path}>
            {LABELS[path][0]}
            <NumberInput name={path} value={String(values[path] ?? "")} onChange={(text) => onChange(path, text)} hint={LABELS[path][1]} error={errors[path]} />
          </label>
        ))}
      </div>
    </fieldset>
  );
}
