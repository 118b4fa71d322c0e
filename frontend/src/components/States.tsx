/** Loading, empty and error states that say what is happening and what to do next. */
import type { ReactNode } from "react";
import { ApiError } from "../api/client";

export function Loading({ what }: { what: string }) {
  return (
    <div className="state state-loading" role="status">
      <span className="spinner" aria-hidden /> Loading {what}…
    </div>
  );
}

export function Empty({ title, children }: { title: string; children?: ReactNode }) {
  return (
    <div className="state state-empty">
      <strong>{title}</strong>
      {children && <div className="state-next">{children}</div>}
    </div>
  );
}

function advice(error: unknown): string {
  if (error instanceof ApiError) {
    if (error.status === 403) return "Your role may not do this: ask an admin for the scientist role.";
    if (error.status === 404) return "It may have been deleted: go back to the campaign list.";
    if (error.status >= 500) return "The server failed: its log says why; try again in a moment.";
    return "Check the request and try again.";
  }
  return "The server cannot be reached: check that `make run` is still running, then retry.";
}

export function ErrorState({ error, retry }: { error: unknown; retry?: () => void }) {
  const message = error instanceof Error ? error.message : String(error);
  return (
    <div className="state state-error" role="alert">
      <strong>Something went wrong: {message}</strong>
      <div className="state-next">{advice(error)}</div>
      {retry && (
        <button type="button" onClick={retry}>
          Retry
        </button>
      )}
    </div>
  );
}

/** Renders a react-query result: loading, error (with retry), or the children with its data. */
export function QueryView<T>({
  query,
  what,
  children,
}: {
  query: { data: T | undefined; error: unknown; isPending: boolean; refetch: () => unknown };
  what: string;
  children: (data: T) => ReactNode;
}) {
  if (query.isPending) return <Loading what={what} />;
  if (query.error || query.data === undefined)
    return <ErrorState error={query.error} retry={() => void query.refetch()} />;
  return <>{children(query.data)}</>;
}
