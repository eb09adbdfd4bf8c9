//! The browser entry point (wasm32). (Placeholder until the web build lands.)
