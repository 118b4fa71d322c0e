/**
 * The one number entry of every form (create, branch, hand-off, scoring): a text input read by
 * ``readNumber`` (src/transforms/decimal.ts), a comma or a point as the decimal separator, in any
 * locale. Beneath it one note: the form's own message (a range, a step, the server's refusal),
 * else why the typed text cannot be read (never guessed), else what will be sent when it differs
 * from what was typed ("sends 0.05" for "0,05"), else the hint.
 */
import { useId, type InputHTMLAttributes, type ReactNode } from "react";
import { readNumber } from "../transforms/decimal";

interface Props extends Omit<InputHTMLAttributes<HTMLInputElement>, "value" | "onChange" | "type" | "name"> {
  name: string;
  value: string;
  onChange: (text: string) => void;
  /** a whole number (a seed, Λ, N_iter): a fraction is refused */
  integer?: boolean;
  /** a message that wins over the reading's: the form's rule or the server's refusal */
  error?: string;
  hint?: ReactNode;
}

export function NumberInput({ name, value, onChange, integer = false, error, hint, ...input }: Props) {
  const noteId = useId();
  const read = readNumber(value, integer);
  const problem = error ?? (!read.ok && !read.empty ? read.message : undefined);
  const sends = read.ok && String(read.value) !== value.trim() ? String(read.value) : null;
  return (
    <>
      <input
        {...input}
        name={name}
        type="text"
        inputMode={integer ? "numeric" : "decimal"}
        autoComplete="off"
        spellCheck={false}
        value={value}
        onChange={(e) => onChange(e.target.value)}
        aria-invalid={problem !== undefined}
        aria-describedby={noteId}
      />
      <span id={noteId} className="number-note" data-note-for={name}>
        {problem !== undefined ? (
          <span className="field-error">{problem}</span>
        ) : sends !== null ? (
          <span className="muted">sends {sends}</span>
        ) : (
          hint && <span className="hint">{hint}</span>
        )}
      </span>
    </>
  );
}
