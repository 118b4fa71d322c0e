/** Short names for the generated API types (src/api/schema.d.ts, from the server's OpenAPI). */
import type { components } from "./schema";

type Schemas = components["schemas"];
export type Me = Schemas["UserOut"];
export type Role = Schemas["Role"];
export type Campaign = Schemas["CampaignOut"];
export type CampaignStatus = Schemas["CampaignStatus"];
export type Run = Schemas["RunOut"];
/** A run's or a campaign's best set: the best re-walked X^i, or without re-walks the final X^i. */
export type BestSet = Schemas["BestSetOut"];
export type Outcome = Schemas["OutcomeOut"];
export type Iteration = Schemas["IterationOut"];
export type IterationReport = Schemas["IterationReport"];
export type Trial = Schemas["TrialOut"];
/** A policy trial as the learning curve's scatter reads it (GET trial-points). */
export type TrialPointRow = Schemas["TrialPointOut"];
export type TrialStatus = Schemas["TrialStatus"];
export type SimMetrics = Schemas["SimTrialMetrics"];
export type RealMetrics = Schemas["RealTrialMetrics"];
export type RealScoring = Schemas["RealScoring-Output"];
/** A stored spec, as the server returns it (every field present). */
export type CampaignSpec = Schemas["CampaignSpec-Output"];
/** A spec to create a campaign from (fields left out take their defaults). */
export type CampaignSpecIn = Schemas["CampaignSpec-Input"];
export type Study = Schemas["StudyOut"];
export type StudyDetail = Schemas["StudyDetail"];
/** One item of a 422 answer's ``detail``. */
export type ValidationItem = Schemas["ValidationItem"];
