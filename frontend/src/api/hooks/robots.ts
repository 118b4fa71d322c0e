/** The real robots (register, edit, retire) and the hand-off of a simulated campaign to one. */
import { keepPreviousData, useQuery } from "@tanstack/react-query";
import { api, unwrap } from "../client";
import { queryKeys } from "../queryKeys";
import type { components } from "../schema";
import { useWrite } from "./write";

type Schemas = components["schemas"];

export function useRobots(enabled = true) {
  return useQuery({ queryKey: queryKeys.robots, enabled, queryFn: async () => unwrap(await api.GET("/api/robots")) });
}

export function useRegisterRobot() {
  return useWrite(async (body: Schemas["RobotIn"]) => unwrap(await api.POST("/api/robots", { body })), queryKeys.robots);
}

export function useUpdateRobot(robotId: number) {
  return useWrite(async (body: Schemas["RobotPatch"]) => unwrap(await api.PATCH("/api/robots/{robot_id}", { params: { path: { robot_id: robotId } }, body })), queryKeys.robots);
}

/** The server's preview of the real campaign a hand-off would make (kept while the next one loads). */
export function useHandoffPreview(robotId: number | null, body: Schemas["HandoffIn"], enabled: boolean) {
  return useQuery({
    queryKey: queryKeys.handoffPreview(robotId, body),
    enabled: robotId !== null && enabled,
    placeholderData: keepPreviousData,
    retry: false,
    queryFn: async () =>
      unwrap(await api.POST("/api/robots/{robot_id}/handoff/preview", { params: { path: { robot_id: robotId! } }, body })),
  });
}

/** Makes the real campaign (the campaign list is read again). */
export function useHandoff(robotId: number | null) {
  return useWrite(async (body: Schemas["HandoffIn"]) => unwrap(await api.POST("/api/robots/{robot_id}/handoff", { params: { path: { robot_id: robotId! } }, body })), queryKeys.campaigns);
}
