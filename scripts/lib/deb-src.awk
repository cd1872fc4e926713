# Used by scripts/install-deps.sh: prints the deb822 stanzas of an apt
# sources file whose Types include "deb" again, as deb-src (the source
# packages of the archives this machine is already configured for).

function flush() {
  if (n > 0 && keep) { for (i = 1; i <= n; i++) print buf[i]; print "" }
  n = 0; keep = 0
}
/^[ \t]*$/ { flush(); next }
/^Types:/ {
  for (i = 2; i <= NF; i++) if ($i == "deb") keep = 1
  buf[++n] = "Types: deb-src"; next
}
{ buf[++n] = $0 }
END { flush() }
