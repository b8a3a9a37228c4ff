#!/bin/sh
# no_libc_alloc: no object built from src/ may call libc's allocator; host
# memory comes from arenas and the TLSF heap (src/arena.h, src/heap.h).
# Runs `nm -u` on every $O/obj/*.o (one check per object) and names each
# object and symbol that breaks the rule. Run from the repository root.
set -u
O=${O:-build/release}
NM=${NM:-nm}
passed=0
failed=0
banned='malloc calloc realloc free strdup strndup aligned_alloc posix_memalign valloc reallocarray'
for obj in "$O"/obj/*.o; do
	[ -e "$obj" ] || continue
	# tests/support.c is built into obj/ too; tests may use libc freely
	case $(basename "$obj") in tests_*) continue ;; esac
	undef=$("$NM" -u "$obj" 2>&1) || {
		echo "FAIL $obj: nm failed: $undef"
		failed=$((failed + 1))
		continue
	}
	bad=""
	for sym in $banned; do
		# nm -u prints "U name", or "U name@GLIBC_x.y" for versioned ones
		if printf '%s\n' "$undef" | awk '{print $NF}' | sed 's/@.*//' | grep -qx "$sym"; then
			bad="$bad $sym"
		fi
	done
	if [ -n "$bad" ]; then
		echo "FAIL $obj references:$bad"
		failed=$((failed + 1))
	else
		passed=$((passed + 1))
	fi
done
if [ $((passed + failed)) -eq 0 ]; then
	echo "FAIL no objects in $O/obj: build first (make), or set O"
	failed=1
fi
echo "no_libc_alloc: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
