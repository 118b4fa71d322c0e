/** The operator's reads and writes: each robot's queue, one trial, and the three kinds of entry. */
import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { ApiError, api, unwrap } from "../api/client";
import { queryKeys } from "../api/queryKeys";
import type { components } from "../api/schema";
import { explainDetail } from "../transforms/entry";

type Schemas = components["schemas"];
export type OperatorTrial = Schemas["OperatorTrialOut"];
export type RobotQueue = Schemas["RobotQueueOut"];
export type Submission = Schemas["SubmissionOut"];
export type ScoreEntry = Schemas["ScoreIn"];
export type InvalidEntry = Schemas["InvalidIn"];
export type Scoring = Schemas["RealScoring-Output"];
export type RobotCampaign = Schemas["RobotCampaignOut"];
export type LoadedSet = Schemas["LoadedSet"];

/** Another operator (or a robot-side script) may move the queue: poll it. */
const QUEUE_POLL_MS = 3_000;

const operatorKeys = queryKeys.operator;

export function useRobotQueues() {
  return useQuery({
    queryKey: operatorKeys.queues,
    queryFn: async () => unwrap(await api.GET("/api/operator/robots")),
    refetchInterval: QUEUE_POLL_MS,
  });
}

export function useRobotQueue(robotId: number) {
  return useQuery({
    queryKey: operatorKeys.queue(robotId),
    queryFn: async () =>
      unwrap(await api.GET("/api/operator/robots/{robot_id}/next", { params: { path: { robot_id: robotId } } })),
    refetchInterval: QUEUE_POLL_MS,
  });
}

export function useOperatorTrial(trialId: number | null) {
  return useQuery({
    queryKey: operatorKeys.trial(trialId ?? 0),
    queryFn: async () =>
      unwrap(await api.GET("/api/operator/trials/{trial_id}", { params: { path: { trial_id: trialId ?? 0 } } })),
    enabled: trialId !== null,
  });
}

export type Entry =
  | { action: "score"; trialId: number; body: ScoreEntry }
  | { action: "correct"; trialId: number; body: ScoreEntry }
  | { action: "invalidate"; trialId: number; body: InvalidEntry };

/** Real-robot trials left waiting past the lab's limit (the operator role or higher); waiting grows with time: polled. */
export function useStaleTrials(enabled: boolean, pollMs: number) {
  return useQuery({
    queryKey: operatorKeys.stale,
    queryFn: async () => unwrap(await api.GET("/api/operator/stale")),
    enabled,
    refetchInterval: pollMs,
  });
}

/** Sends one entry; the server takes each idempotency key once, so a retry is harmless. */
export function useEntry(robotId: number) {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: async (entry: Entry): Promise<Submission> => {
      const path = { robot_id: robotId, trial_id: entry.trialId };
      if (entry.action === "invalidate")
        return unwrap(
          await api.POST("/api/operator/robots/{robot_id}/trials/{trial_id}/invalidate", {
            params: { path },
            body: entry.body,
          }),
        );
      const url =
        entry.action === "score"
          ? "/api/operator/robots/{robot_id}/trials/{trial_id}/score"
          : "/api/operator/robots/{robot_id}/trials/{trial_id}/correct";
      return unwrap(await api.POST(url, { params: { path }, body: entry.body }));
    },
    onSettled: () => queryClient.invalidateQueries({ queryKey: operatorKeys.all }),
  });
}

/** A server refusal in the operator's words: each field error names its field (``loc``). */
export function explain(error: unknown, scale?: Scoring): string {
  if (!(error instanceof ApiError)) return "The server cannot be reached; the entry was not sent. Try again.";
  if (error.status === 403) return "Your account cannot enter scores: ask an admin for the operator role.";
  return explainDetail(error.detail, scale);
}

/** A fresh idempotency key: one per entry the operator means to make. */
export function newKey(): string {
  return crypto.randomUUID();
}
