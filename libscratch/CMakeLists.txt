# libscratch: pit and scratch fields (MATH.md section 7). Filled by its own issue.
