#!/bin/sh
# stack.sh ROOT "CALLER>CALLEE ..." CI-FILE...: the deepest static call path from
# ROOT, with each function's frame, from GCC's -fcallgraph-info=su files (.ci,
# one per object: every function's own frame in bytes and its direct calls).
# Indirect calls (the method table, the port's ops) are GCC's "__indirect_call";
# the second argument names what they reach in this image ("pl_render>hybrid_render"):
# a callee matches a node title or its last ":"-part. A cycle (recursion) is
# cut and reported. Prints "stack_static=BYTES" and the path, deepest first, as
# "  BYTES FUNCTION (FILE)". Library calls without a .ci (libgcc) count 0.
set -u
root=$1 extra=$2
shift 2
awk -v root="$root" -v extra="$extra" '
	function short(t) { sub(/^.*:/, "", t); return t }
	/^node:/ {
		t = $0; sub(/^.*title: "/, "", t); sub(/".*$/, "", t)
		l = $0; sub(/^.*label: "/, "", l); sub(/".*$/, "", l)
		if (l ~ /[0-9]+ bytes/) {
			b = l; sub(/ bytes.*$/, "", b); sub(/^.*\\n/, "", b)
			f = l; sub(/^[^\\]*\\n/, "", f); sub(/:.*$/, "", f)
			bytes[t] = b + 0; file[t] = f; def[t] = 1
			byname[short(t)] = t
		}
		next
	}
	/^edge:/ {
		s = $0; sub(/^.*sourcename: "/, "", s); sub(/".*$/, "", s)
		d = $0; sub(/^.*targetname: "/, "", d); sub(/".*$/, "", d)
		if (d == "__indirect_call") next
		if (!((s, d) in seen)) { seen[s, d] = 1; nout[s]++; out[s, nout[s]] = d }
		next
	}
	function resolve(t) { return (t in def) ? t : ((short(t) in byname) ? byname[short(t)] : t) }
	# deepest(t): frame of t plus the deepest callee path; memoised, cycles cut
	function deepest(t,   i, c, v, best, bc) {
		t = resolve(t)
		if (t in memo) return memo[t]
		if (t in onpath) { cyc = cyc " " short(t); return 0 }
		onpath[t] = 1
		best = 0; bc = ""
		for (i = 1; i <= nout[t]; i++) {
			c = resolve(out[t, i]); v = deepest(c)
			if (v > best) { best = v; bc = c }
		}
		delete onpath[t]
		memo[t] = bytes[t] + best; next_of[t] = bc
		return memo[t]
	}
	END {
		n = split(extra, e, " ")
		for (i = 1; i <= n; i++) {
			split(e[i], p, ">"); s = resolve(p[1])
			nout[s]++; out[s, nout[s]] = p[2]
		}
		total = deepest(root)
		printf "stack_static=%d%s\n", total, cyc != "" ? " (recursion cut at:" cyc ")" : ""
		for (t = resolve(root); t != ""; t = next_of[t])
			printf "  %6d %s (%s)\n", bytes[t], short(t), (t in file) ? file[t] : "no .ci"
	}' "$@"
