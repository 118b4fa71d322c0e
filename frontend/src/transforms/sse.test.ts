import { describe, expect, it } from "vitest";
import { SseParser } from "./sse";

describe("SseParser", () => {
  it("splits events on blank lines, across chunk boundaries, joining data lines", () => {
    const parser = new SseParser();
    expect(parser.feed("event: progress\ndata: {\"a\"")).toEqual([]);
    expect(parser.feed(":1}\n\ndata: x\ndata: y\nid: 7\n\n")).toEqual([
      { event: "progress", data: '{"a":1}', id: null },
      { event: "message", data: "x\ny", id: "7" },
    ]);
  });

  it("ignores comments (keep-alives) and handles CRLF split between chunks", () => {
    const parser = new SseParser();
    expect(parser.feed(": ping\r\n\r\ndata: z\r")).toEqual([]);
    expect(parser.feed("\n\r\n")).toEqual([{ event: "message", data: "z", id: null }]);
  });
});
