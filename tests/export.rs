//! Exported frames, roses and ParaView files read back.
