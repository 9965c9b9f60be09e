-- wrk: POST the file $OBJMEM_BODY to /v1/recognize, as a robot would.
local file = assert(io.open(os.getenv("OBJMEM_BODY"), "rb"))
wrk.method = "POST"
wrk.path = "/v1/recognize"
wrk.body = file:read("*all")
wrk.headers["Content-Type"] = "application/octet-stream"
file:close()

-- Non-200 answers are reported, so a run of errors cannot pass for speed.
function done(summary, latency, requests)
  io.write(string.format("non-2xx answers: %d\n", summary.errors.status))
end
