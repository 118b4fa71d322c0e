/** The admin's reads and writes: users (create, role, disable) and tokens (create, revoke). */
import { useQuery } from "@tanstack/react-query";
import { api, unwrap } from "../client";
import { queryKeys } from "../queryKeys";
import type { components } from "../schema";
import { useWrite } from "./write";

type Schemas = components["schemas"];

export function useUsers() {
  return useQuery({ queryKey: queryKeys.users, queryFn: async () => unwrap(await api.GET("/api/users")) });
}

export function useCreateUser() {
  return useWrite(async (body: Schemas["UserCreate"]) => unwrap(await api.POST("/api/users", { body })), queryKeys.users);
}

export function useUpdateUser(userId: number) {
  return useWrite(async (body: Schemas["UserPatch"]) => unwrap(await api.PATCH("/api/users/{user_id}", { params: { path: { user_id: userId } }, body })), queryKeys.users);
}

/** An admin's reset: a random password (shown once in the answer); the user's sessions end. */
export function useResetPassword(userId: number) {
  return useWrite(async () => unwrap(await api.POST("/api/users/{user_id}/password", { params: { path: { user_id: userId } }, body: {} })), queryKeys.tokens);
}

/** API tokens and log-in sessions. */
export function useTokens() {
  return useQuery({ queryKey: queryKeys.tokens, queryFn: async () => unwrap(await api.GET("/api/tokens")) });
}

/** A token for you, or for a new token-only user (who then shows among the users). */
export function useCreateToken() {
  return useWrite(async (body: Schemas["TokenCreate"]) => unwrap(await api.POST("/api/tokens", { body })), queryKeys.tokens, queryKeys.users);
}

export function useRevokeToken() {
  return useWrite(async (id: number) => unwrap(await api.DELETE("/api/tokens/{token_id}", { params: { path: { token_id: id } } })), queryKeys.tokens);
}
