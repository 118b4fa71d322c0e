/** The admin's page: users (create, role, disable, reset a password) and tokens (create and see once, revoke),
 * with the open log-in sessions, which can be ended the same way. */
import { useState } from "react";
import { useCreateToken, useCreateUser, useResetPassword, useRevokeToken, useTokens, useUpdateUser, useUsers } from "../api/queries";
import type { components } from "../api/schema";
import type { Role } from "../api/types";
import { can, useSession } from "../auth";
import { ActionForm, problem, RoleSelect } from "../components/forms";
import { fmtDate } from "../components/format";
import { Empty, QueryView } from "../components/States";

type User = components["schemas"]["UserOut"];
type Token = components["schemas"]["TokenOut"];

export function AdminPage() {
  const { me } = useSession();
  if (!can.administer(me?.role)) return <Empty title="Users and tokens are for an admin.">Ask an admin.</Empty>;
  return (
    <section className="page">
      <div className="page-head">
        <div>
          <h1>Users and tokens</h1>
          <div className="sub">Who can use the lab, with which role; the API tokens of scripts and workers; the open log-in sessions.</div>
        </div>
      </div>
      <UsersSection myId={me?.id ?? 0} />
      <TokensSection />
    </section>
  );
}

function UsersSection({ myId }: { myId: number }) {
  const users = useUsers();
  const create = useCreateUser();
  const [username, setUsername] = useState("");
  const [password, setPassword] = useState("");
  const [role, setRole] = useState<Role>("operator");
  return (
    <section>
      <h2>Users</h2>
      <ActionForm label="Create a user" submit="Create user" mutation={create}
        variables={{ username: username.trim(), role, password: password === "" ? null : password }}
        check={() => (username.trim() === "" ? "Enter a user name." : null)}
        done={(user) => {
          setUsername("");
          setPassword("");
          return `Created ${user.role} ${user.username}${password === "" ? " (token-only: no password)" : ""}.`;
        }}>
        <label>
          User name
          <input name="new-username" value={username} onChange={(e) => setUsername(e.target.value)} autoComplete="off" />
        </label>
        <label>
          Password <span className="hint">(8 or more characters; empty: token-only)</span>
          <input name="new-password" type="password" value={password} onChange={(e) => setPassword(e.target.value)} autoComplete="new-password" />
        </label>
        <label>
          Role
          <RoleSelect name="new-role" value={role} onChange={setRole} />
        </label>
      </ActionForm>
      <QueryView query={users} what="the users">
        {(rows) => (
          <div className="table-wrap" style={{ marginTop: "1rem" }}>
            <table data-testid="user-table">
              <thead>
                <tr>
                  <th className="num">Id</th>
                  <th>User</th>
                  <th>Role</th>
                  <th>State</th>
                  <th>Created</th>
                  <th aria-label="actions" />
                </tr>
              </thead>
              <tbody>
                {rows.map((u) => (
                  <UserRow key={u.id} user={u} self={u.id === myId} />
                ))}
              </tbody>
            </table>
          </div>
        )}
      </QueryView>
    </section>
  );
}

function UserRow({ user, self }: { user: User; self: boolean }) {
  const update = useUpdateUser(user.id);
  const resetPassword = useResetPassword(user.id);
  const [reset, setReset] = useState<string | null>(null);
  return (
    <tr data-username={user.username}>
      <td className="num">{user.id}</td>
      <td>
        {user.username}
        {self && <span className="muted"> (you)</span>}
      </td>
      <td>
        <RoleSelect label={`role of ${user.username}`} value={user.role} disabled={self} onChange={(r) => update.mutate({ role: r })} />
      </td>
      <td>{user.active ? "active" : <span className="badge status-cancelled">disabled</span>}</td>
      <td>{fmtDate(user.created_at)}</td>
      <td>
        {!self && (
          <button type="button" className={user.active ? "danger" : ""} onClick={() => update.mutate({ active: !user.active })}>
            {user.active ? "Disable" : "Enable"}
          </button>
        )}{" "}
        {!self && (
          <button
            type="button"
            disabled={resetPassword.isPending}
            title="A random password, shown once; their log-in sessions end"
            onClick={() => {
              if (window.confirm(`Reset the password of ${user.username}? Their log-in sessions end.`))
                resetPassword.mutate(undefined, { onSuccess: (answer) => setReset(answer.password ?? null) });
            }}
          >
            Reset password
          </button>
        )}
        {reset && (
          <div className="notice" role="alert" aria-label={`New password of ${user.username}`}>
            New password of {user.username}, shown once: <code className="secret" data-testid="reset-password">{reset}</code>{" "}
            <button type="button" onClick={() => setReset(null)}>Done, hide it</button>
          </div>
        )}
        {(update.error ?? resetPassword.error) && <div className="field-error">{problem(update.error ?? resetPassword.error)}</div>}
      </td>
    </tr>
  );
}

function TokensSection() {
  const tokens = useTokens();
  const create = useCreateToken();
  const revoke = useRevokeToken();
  const [name, setName] = useState("");
  const [forNewUser, setForNewUser] = useState("");
  const [role, setRole] = useState<Role>("worker");
  const [secret, setSecret] = useState<{ token: string; info: Token } | null>(null);
  return (
    <section>
      <h2>API tokens and log-in sessions</h2>
      <ActionForm label="Create a token" submit="Create token" mutation={create}
        variables={{ name: name.trim(), ...(forNewUser.trim() ? { for_new_user: forNewUser.trim(), role } : {}) }}
        check={() => (name.trim() === "" ? "Name the token (what uses it: nao-34-script, lab-node-2)." : null)}
        done={(made) => {
          setSecret(made);
          setName("");
          setForNewUser("");
          return null;
        }}>
        <label>
          Token name
          <input name="token-name" value={name} onChange={(e) => setName(e.target.value)} autoComplete="off" />
        </label>
        <label>
          For a new token-only user <span className="hint">(empty: for you)</span>
          <input name="token-user" value={forNewUser} onChange={(e) => setForNewUser(e.target.value)} autoComplete="off" />
        </label>
        <label>
          Their role
          <RoleSelect name="token-role" value={role} disabled={forNewUser.trim() === ""} onChange={setRole} />
        </label>
      </ActionForm>
      {revoke.error && <p className="field-error">{problem(revoke.error)}</p>}
      {secret && (
        <div className="notice" role="alert" aria-label="New token">
          <p>
            Token <strong>{secret.info.name}</strong> of {secret.info.username}: copy it now, it is shown only once.
          </p>
          <code className="secret" data-testid="new-token">
            {secret.token}
          </code>{" "}
          <button type="button" onClick={() => void navigator.clipboard?.writeText(secret.token)}>
            Copy
          </button>{" "}
          <button type="button" onClick={() => setSecret(null)}>
            Done, hide it
          </button>
        </div>
      )}
      <QueryView query={tokens} what="the tokens">
        {(rows) => (
          <div className="table-wrap" style={{ marginTop: "1rem" }}>
            <table data-testid="token-table">
              <thead>
                <tr>
                  <th className="num">Id</th>
                  <th>Kind</th>
                  <th>Name</th>
                  <th>Owner</th>
                  <th>Starts with</th>
                  <th>Created</th>
                  <th>Expires</th>
                  <th>State</th>
                  <th aria-label="actions" />
                </tr>
              </thead>
              <tbody>
                {rows.map((t) => (
                  <tr key={t.id} data-token-id={t.id}>
                    <td className="num">{t.id}</td>
                    <td>{t.kind === "session" ? "log-in session" : "API token"}</td>
                    <td>{t.name}</td>
                    <td>{t.username ?? t.user_id}</td>
                    <td className="mono">{t.prefix}…</td>
                    <td>{fmtDate(t.created_at)}</td>
                    <td>{t.expires_at ? fmtDate(t.expires_at) : "never"}</td>
                    <td>{t.revoked_at ? <span className="badge status-cancelled">revoked {fmtDate(t.revoked_at)}</span> : "valid"}</td>
                    <td>
                      {!t.revoked_at && (
                        <button type="button" className="danger" onClick={() => revoke.mutate(t.id)}>
                          {t.kind === "session" ? "End session" : "Revoke"}
                        </button>
                      )}
                    </td>
                  </tr>
                ))}
              </tbody>
            </table>
          </div>
        )}
      </QueryView>
    </section>
  );
}
