/** Studies: groups of campaigns read together. */
import { useQuery } from "@tanstack/react-query";
import { api, unwrap } from "../client";
import { queryKeys } from "../queryKeys";
import type { components } from "../schema";
import { useWrite } from "./write";

/** The studies, newest first. */
export function useStudies() {
  return useQuery({ queryKey: queryKeys.studies, queryFn: async () => unwrap(await api.GET("/api/studies")) });
}

/** A study with its campaigns. */
export function useStudy(id: number) {
  return useQuery({ queryKey: queryKeys.study(id), queryFn: async () => unwrap(await api.GET("/api/studies/{study_id}", { params: { path: { study_id: id } } })) });
}

export function useCreateStudy() {
  return useWrite(async (body: components["schemas"]["StudyIn"]) => unwrap(await api.POST("/api/studies", { body })), queryKeys.studies);
}
