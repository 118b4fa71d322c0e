/** The parts the admin's, the studies' and the robots' forms share: a role select, and a form that checks, sends and says what came of it. */
import type { UseMutationResult } from "@tanstack/react-query";
import { useState, type FormEvent, type ReactNode } from "react";
import { ApiError } from "../api/client";
import type { Role } from "../api/types";
import { explainDetail } from "../transforms/entry";

export const ROLES: Role[] = ["admin", "scientist", "operator", "viewer", "worker"];

/** A server refusal (its field and rule) or an unreachable server, in words. */
export function problem(error: unknown): string {
  if (error instanceof ApiError) return explainDetail(error.detail);
  return "The server cannot be reached; nothing was changed. Try again.";
}

export function RoleSelect({
  value,
  onChange,
  name,
  label,
  disabled = false,
}: {
  value: Role;
  onChange: (role: Role) => void;
  name?: string;
  /** Its accessible name, where no label wraps it. */
  label?: string;
  disabled?: boolean;
}) {
  return (
    <select name={name} aria-label={label} value={value} disabled={disabled} onChange={(e) => onChange(e.target.value as Role)}>
      {ROLES.map((r) => (
        <option key={r}>{r}</option>
      ))}
    </select>
  );
}

/**
 * A card form of fields and one submit button: `check` may refuse before anything is sent (its
 * message shown), else `mutation` is sent `variables`; then the status says what `done` makes
 * of the answer, or the server's refusal.
 */
export function ActionForm<T, V>({
  label,
  heading = false,
  submit,
  mutation,
  variables,
  check,
  done,
  children,
}: {
  /** The form's name (and its heading, with `heading`). */
  label: string;
  heading?: boolean;
  submit: string;
  mutation: UseMutationResult<T, Error, V>;
  variables: V;
  check: () => string | null;
  done: (made: T) => string | null;
  children: ReactNode;
}) {
  const [message, setMessage] = useState<string | null>(null);
  function send(event: FormEvent) {
    event.preventDefault();
    const refusal = check();
    if (refusal !== null) setMessage(refusal);
    else mutation.mutate(variables, { onSuccess: (made) => setMessage(done(made)), onError: (error) => setMessage(problem(error)) });
  }
  return (
    <form className={heading ? "card form-row" : "card"} onSubmit={send} aria-label={label}>
      {heading && <h2>{label}</h2>}
      <div className="form-grid">{children}</div>
      <div className="form-actions" style={{ marginTop: "0.75rem" }}>
        <button type="submit" className="primary" disabled={mutation.isPending}>
          {submit}
        </button>
        {message && <span role="status">{message}</span>}
      </div>
    </form>
  );
}
