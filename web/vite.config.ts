// The studio's bundle goes into the Python package (src/repertoire/web/static), so that
// `pip install .` serves it with no Node. STUDIO_OUT builds elsewhere: CI compares a fresh
// build there with the committed bundle.
import { defineConfig } from "vite";
import react from "@vitejs/plugin-react";

const outDir = process.env.STUDIO_OUT ?? "../src/repertoire/web/static";

export default defineConfig({
  plugins: [react()],
  base: "/",
  build: { outDir, emptyOutDir: true, sourcemap: false, chunkSizeWarningLimit: 1500 },
  server: { proxy: { "/api": "http://127.0.0.1:8765", "/ws": { target: "ws://127.0.0.1:8765", ws: true } } },
});
