#!/bin/sh
# profile.sh ELF PROF [N [NM]]: the N (default 15) functions of ELF that executed the
# most instructions, from the per-block counts the insn plugin writes with
# prof=PROF ("vaddr instructions executions" per translated block). A block is
# charged to the function its first instruction is in, and a block left early
# by an exception is counted whole: a profile, not the exact per-frame count.
set -u
# NM: the target's nm (default arm-none-eabi-nm).
elf=$1 prof=$2 n=${3:-15} nm=${4:-arm-none-eabi-nm}
$nm -n "$elf" | awk '$2 ~ /^[tTwW]$/ { print $1, $3 }' |
awk '
	function hex(x,  i, v) { x = tolower(x); v = 0
		for (i = 1; i <= length(x); i++) v = v * 16 + index("0123456789abcdef", substr(x, i, 1)) - 1
		return v }
	FNR == NR { a[++ns] = hex($1); s[ns] = $2; next }
	{ v = hex($1); lo = 1; hi = ns; best = 0
	  while (lo <= hi) { mid = int((lo + hi) / 2); if (a[mid] <= v) { best = mid; lo = mid + 1 } else hi = mid - 1 }
	  name = best ? s[best] : "?"; c[name] += $2 * $3; tot += $2 * $3 }
	END { for (k in c) printf "%12.0f %5.1f%% %s\n", c[k], 100 * c[k] / tot, k }
' - "$prof" | sort -rn | head -n "$n"
