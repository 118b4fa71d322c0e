/** The server's 422 answer -> one message per form field, keyed by the field's dotted path. */
import type { ValidationItem } from "../api/types";

/** The key of the form-wide message (errors that name no field). */
export const FORM = "";

function isItem(value: unknown): value is ValidationItem {
  if (typeof value !== "object" || value === null) return false;
  const item = value as Record<string, unknown>;
  return Array.isArray(item.loc) && typeof item.msg === "string";
}

/** Pydantic prefixes custom errors with "Value error, "; the rule itself is what the user needs. */
function cleanMessage(msg: string): string {
  return msg.replace(/^(Value|Assertion) error, /, "");
}

/**
 * Maps FastAPI's `detail` (a list of {loc, msg}, or a plain string) to {"parameters.X_tot.eps": msg}.
 * A parameter given by its list index is named by `parameterNames[index]`, so the message lands at
 * the row of the form it concerns; "body" and "spec" prefixes are dropped. The field is read from
 * `loc` only: the server locates a rule spanning several fields at the field it names.
 */
export function fieldErrors(
  detail: unknown,
  parameterNames: readonly string[] = [],
): Record<string, string> {
  const errors: Record<string, string> = {};
  const add = (key: string, msg: string) => {
    errors[key] = errors[key] ? `${errors[key]}; ${msg}` : msg;
  };
  if (typeof detail === "string") {
    add(FORM, detail);
    return errors;
  }
  if (!Array.isArray(detail)) {
    add(FORM, "The server refused the request.");
    return errors;
  }
  for (const item of detail) {
    if (!isItem(item)) continue;
    const loc = [...item.loc];
    while (loc[0] === "body" || loc[0] === "spec") loc.shift();
    if (loc[0] === "parameters" && typeof loc[1] === "number") {
      loc[1] = parameterNames[loc[1]] ?? loc[1];
    }
    // The server locates every error at the field it concerns (a rule spanning fields too).
    add(loc.join("."), cleanMessage(item.msg));
  }
  return errors;
}
