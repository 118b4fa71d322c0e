/** viser's client in an iframe, sandboxed: scripts only, in an opaque origin.
 *
 * A same-origin frame shares the page's renderer process, so its WebGL (drawn on the CPU where
 * there is no GPU) stalled the page around it for seconds: the scoring form and the dashboard
 * answered late. Sandboxed, the frame runs in a process of its own, and it cannot read the
 * dashboard's storage or token; the file's URL carries its own short-lived token (see
 * api/playback.ts), and the server lets any origin read the file (docs/server.md). */
export function ViserFrame({ title, src, testId }: { title: string; src: string | undefined; testId: string }) {
  return <iframe className="playback" title={title} src={src} sandbox="allow-scripts" data-testid={testId} />;
}
