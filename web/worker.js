// The browser viewer's simulation worker (src/app/runner/browser.rs): the page's own module,
// instantiated from the compiled module the page posts first, then stepping the simulation in
// `simulation_worker` (which takes over the worker's messages).
import init, { simulation_worker } from "./pkg/crumble.js";

self.onmessage = async (event) => {
  self.onmessage = null;
  await init({ module_or_path: event.data });
  simulation_worker();
};
