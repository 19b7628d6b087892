"""The MCAP byte format, once: record layouts, the guard against lying files, chunks, the
summary, a writer that copies chunks as stored, and the concatenation of parts."""
