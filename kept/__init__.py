"""The kept-data tools: a kept bed copied instead of built (bedseed), kept runs copied into a
profile (seed), a sweep's runs kept in reference/ (keep). They read the pipeline's config; the
pipeline's Makefile calls them, never its modules."""
