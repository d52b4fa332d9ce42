# SPF tests (link sandbridge_spf).
