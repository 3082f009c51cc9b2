#!/usr/bin/env bash
# Every relative markdown link in README.md and docs/*.md must name an existing file or folder.
#   bash scripts/check_doc_links.sh   (from anywhere; exit status 1 on a broken link; anchors not checked)
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bad=0; n=0
for f in README.md docs/*.md; do
  d=$(dirname "$f")
  while IFS= read -r t; do
    t=${t%%#*}; [ -z "$t" ] && continue
    case "$t" in http://*|https://*|mailto:*) continue ;; esac
    n=$((n+1))
    [ -e "$d/$t" ] || { echo "BROKEN $f -> $t"; bad=$((bad+1)); }
  done < <(grep -oE '\]\([^) ]+\)' "$f" | sed -E 's/^\]\(//; s/\)$//')
done
echo "links checked: $n, broken: $bad"
[ $bad -eq 0 ]
