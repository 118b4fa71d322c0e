/** Your account: who you are, and a change of your own password (the current one proves it is
 * you; your other log-in sessions end). */
import { useMutation } from "@tanstack/react-query";
import { useState, type FormEvent } from "react";
import { api, unwrap } from "../api/client";
import { useSession } from "../auth";
import { problem } from "../components/forms";

const MIN_PASSWORD_CHARS = 8;

export function AccountPage() {
  const { me } = useSession();
  const [current, setCurrent] = useState("");
  const [next, setNext] = useState("");
  const [again, setAgain] = useState("");
  const [message, setMessage] = useState<{ text: string; ok: boolean } | null>(null);
  const change = useMutation({
    mutationFn: async () =>
      unwrap(await api.POST("/api/auth/password", { body: { current_password: current, new_password: next } })),
    onSuccess: (answer) => {
      const others = answer.sessions_ended;
      setMessage({
        ok: true,
        text: `Password changed. ${others === 0 ? "No other log-in session was open." : `${others} other log-in session${others === 1 ? "" : "s"} ended.`}`,
      });
      setCurrent("");
      setNext("");
      setAgain("");
    },
    onError: (error) => setMessage({ ok: false, text: problem(error) }),
  });
  function submit(event: FormEvent) {
    event.preventDefault();
    const refusal =
      current === "" ? "Enter your current password."
      : next.length < MIN_PASSWORD_CHARS ? `Enter a new password of ${MIN_PASSWORD_CHARS} or more characters.`
      : next !== again ? "The two new passwords differ: type the same one twice."
      : null;
    if (refusal) setMessage({ ok: false, text: refusal });
    else change.mutate();
  }
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <h1>Your account</h1>
          <div className="sub">
            {me?.username}, {me?.role}. "Log out" ends this session on the server too.
          </div>
        </div>
      </div>
      <form className="card" onSubmit={submit} aria-label="Change your password">
        <h2>Change your password</h2>
        <div className="form-grid">
          <label>
            Current password
            <input name="current-password" type="password" autoComplete="current-password" value={current} onChange={(e) => setCurrent(e.target.value)} />
          </label>
          <label>
            New password <span className="hint">({MIN_PASSWORD_CHARS} or more characters)</span>
            <input name="new-password" type="password" autoComplete="new-password" value={next} onChange={(e) => setNext(e.target.value)} />
          </label>
          <label>
            New password, again
            <input name="new-password-again" type="password" autoComplete="new-password" value={again} onChange={(e) => setAgain(e.target.value)} />
          </label>
        </div>
        <div className="form-actions" style={{ marginTop: "0.75rem" }}>
          <button type="submit" className="primary" disabled={change.isPending}>
            Change password
          </button>
          {message && (
            <span role={message.ok ? "status" : "alert"} className={message.ok ? "" : "field-error"}>
              {message.text}
            </span>
          )}
        </div>
        <p className="muted">Your other log-in sessions end; this one and your API tokens go on (revoke a token on the Users page, or ask an admin).</p>
      </form>
    </section>
  );
}
