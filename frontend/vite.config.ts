/// <reference types="vitest/config" />
import react from "@vitejs/plugin-react";
import { defineConfig } from "vite";

// The server (stridelab serve) serves the build at / and the API under /api; `npm run dev` proxies to it.
const server = process.env.STRIDELAB_URL ?? "http://127.0.0.1:8000";

export default defineConfig({
  plugins: [react()],
  build: {
    outDir: "../backend/static",
    emptyOutDir: true,
    chunkSizeWarningLimit: 900,
  },
  server: { proxy: { "/api": server, "/viser": server } },
  test: { include: ["src/**/*.test.ts"], environment: "node" },
});
