/** Who is logged in: the session token (localStorage) and the user it belongs to, with their role. */
import { useQuery, useQueryClient } from "@tanstack/react-query";
import { createContext, useContext, useEffect, useState, type ReactNode } from "react";
import { api, getToken, setToken, unwrap } from "./api/client";
import { queryKeys } from "./api/queryKeys";
import type { Me } from "./api/types";

/** Who may do what in the dashboard; the server checks the same rules on every write. */
/** Where a role lands after log-in: an operator on the operator page, everyone else on the list. */
export function homeOf(role: string | undefined): string {
  return role === "operator" ? "/operator" : "/";
}

export const can = {
  administer: (role: string | undefined) => role === "admin",
  steer: (role: string | undefined) => role === "admin" || role === "scientist",
  operate: (role: string | undefined) => role === "admin" || role === "scientist" || role === "operator",
};

interface Session {
  token: string | null;
  me: Me | undefined;
  loading: boolean;
  /** Logs in; resolves to the user's role (an operator lands on the operator page). */
  logIn: (username: string, password: string) => Promise<string>;
  /** Ends the session on the server (its token is refused from then on), then here. */
  logOut: () => Promise<void>;
}

const SessionContext = createContext<Session | null>(null);

export function SessionProvider({ children }: { children: ReactNode }) {
  const [token, setTokenState] = useState(getToken);
  const queryClient = useQueryClient();
  useEffect(() => {
    const sync = () => setTokenState(getToken());
    window.addEventListener("stridelab:auth", sync);
    window.addEventListener("storage", sync);
    return () => {
      window.removeEventListener("stridelab:auth", sync);
      window.removeEventListener("storage", sync);
    };
  }, []);
  const me = useQuery({
    queryKey: queryKeys.me(token),
    queryFn: async () => unwrap(await api.GET("/api/auth/me")),
    enabled: token !== null,
    retry: false,
  });
  const session: Session = {
    token,
    me: me.data,
    loading: token !== null && me.isPending,
    async logIn(username, password) {
      const answer = unwrap(await api.POST("/api/auth/login", { body: { username, password } }));
      setToken(answer.access_token);
      return answer.user.role;
    },
    async logOut() {
      try {
        await api.POST("/api/auth/logout");
      } finally {
        // Forgotten here even if the server cannot be reached (the session then expires there).
        setToken(null);
        queryClient.clear();
      }
    },
  };
  return <SessionContext.Provider value={session}>{children}</SessionContext.Provider>;
}

export function useSession(): Session {
  const session = useContext(SessionContext);
  if (!session) throw new Error("useSession outside SessionProvider");
  return session;
}
