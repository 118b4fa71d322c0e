/** Live progress: the server's SSE stream read with fetch (so it carries the bearer token). */
import { SseParser, type SseEvent } from "../transforms/sse";
import { authHeaders } from "./client";

export type LiveState = "connecting" | "live" | "offline";

/**
 * Follows `url` until `signal` aborts, after the event `after` (null: from now), reconnecting
 * after a drop (1 s, doubling to 15 s) and resuming after the last event seen (Last-Event-ID).
 * Calls `onEvent` for each event and `onState` on changes.
 */
export async function followEvents(
  url: string,
  after: number | null,
  onEvent: (event: SseEvent) => void,
  onState: (state: LiveState) => void,
  signal: AbortSignal,
): Promise<void> {
  let lastId: string | null = after === null ? null : String(after);
  let delayMs = 1000;
  while (!signal.aborted) {
    onState("connecting");
    try {
      const headers: Record<string, string> = { ...authHeaders(), Accept: "text/event-stream" };
      if (lastId) headers["Last-Event-ID"] = lastId;
      const response = await fetch(url, { headers, signal });
      if (!response.ok || !response.body) throw new Error(`HTTP ${response.status}`);
      onState("live");
      delayMs = 1000;
      const parser = new SseParser();
      const reader = response.body.pipeThrough(new TextDecoderStream()).getReader();
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        for (const event of parser.feed(value)) {
          if (event.id) lastId = event.id;
          onEvent(event);
        }
      }
    } catch {
      if (signal.aborted) return;
    }
    onState("offline");
    await new Promise((resolve) => setTimeout(resolve, delayMs));
    delayMs = Math.min(delayMs * 2, 15_000);
  }
}
