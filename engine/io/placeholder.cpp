namespace skelarm::io {}
