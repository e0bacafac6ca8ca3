// Module worker for the viewer: computes the KG error (kg-error.js) off the
// main thread. In: { pairs: [[originalFrames, decodedFrames], ...] }.
import { kgError } from './kg-error.js';

self.onmessage = (event) => {
  try {
    const result = kgError(event.data.pairs);
    self.postMessage({ result }, result.perPrimitive.map((r) => r.candidateError.buffer));
  } catch (e) {
    self.postMessage({ error: String(e && e.message || e) });
  }
};
