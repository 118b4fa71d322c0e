/**
 * The dashboard's data hooks, one module per resource (./hooks/), every query key from one
 * factory (./queryKeys.ts); the live-event subscription (./hooks/live.ts) patches the cache by
 * those keys (./liveCache.ts).
 */
export * from "./hooks/campaigns";
export * from "./hooks/live";
export * from "./hooks/robots";
export * from "./hooks/studies";
export * from "./hooks/trials";
export * from "./hooks/users";
export { queryKeys, type TrialQuery } from "./queryKeys";
