#!/usr/bin/env bash
# Writes the shell completions of the StyleVR tools from their own --help, so that the
# completions list exactly the options the tools take:
#   stylevr.bash   bash: one file, `complete -F` for every tool
#   _stylevr       zsh:  `#compdef` for every tool
#   stylevr.fish   fish
#
# usage: completions/generate.sh [-o DIR] TOOL...
#   TOOL  path of a tool binary (build/bin/bvh-import ...); its name is the file name
#   -o    where to write the three files; default: the folder of this script
#
# What an option's value completes to comes from its --help line:
#   a {a,b,c} choice list                           those values
#   FLOAT, INT, UINT                                nothing (a number)
#   "built-in name (a, b) or a JSON file"           a, b and *.json files
#   a description naming a FOLDER                   folders
#   a description naming a file ("BVH file")        files (*.bvh when it says which)
#   anything else                                   nothing
# The description's first clause (up to the first ';') decides. Tools are written in
# name order, so the output depends only on the tools' --help texts.
set -euo pipefail
export LC_ALL=C

out=$(cd "$(dirname "$0")" && pwd)
if [[ ${1:-} == -o ]]; then
  [[ $# -ge 2 ]] || { echo "usage: $0 [-o DIR] TOOL..." >&2; exit 2; }
  out=$2
  shift 2
fi
[[ $# -ge 1 ]] || { echo "usage: $0 [-o DIR] TOOL..." >&2; exit 2; }
mkdir -p "$out"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# ---- parsing: TOOL --help -> one record a line, fields separated by tabs --------------
#   opt  SHORTS LONGS TAKES_VALUE KIND VALUES EXT DESCRIPTION
#   pos  NAME   -     1           KIND VALUES EXT DESCRIPTION
# SHORTS, LONGS, VALUES: space separated ("-" when empty); KIND: none choice file dir names.
parse_help() {
  awk '
    function trim(s) { sub(/^[ \t]+/, "", s); sub(/[ \t]+$/, "", s); return s }
    function orempty(s) { return s == "" ? "-" : s }
    function emit(section, name_part, desc,    n, tok, names, type, rest, i, shorts, longs,
                  takes, kind, values, ext, clause, m, list, parts, upper) {
      name_part = trim(name_part)
      desc = trim(desc)
      n = index(name_part, " ")
      names = n ? substr(name_part, 1, n - 1) : name_part
      rest = n ? trim(substr(name_part, n + 1)) : ""
      type = rest
      sub(/ .*/, "", type)
      takes = (rest != "" && rest !~ /^(Needs|Excludes):/) ? 1 : 0
      if (!takes) type = ""
      clause = desc
      sub(/;.*/, "", clause)
      kind = "none"; values = ""; ext = ""
      if (match(type, /\{[^}]*\}/)) {
        list = substr(type, RSTART + 1, RLENGTH - 2)
        gsub(/,/, " ", list)
        kind = "choice"; values = list
      } else if (type ~ /^(FLOAT|INT|UINT|NUMBER)/) {
        kind = "none"
      } else if (takes || section == "pos") {
        if (match(clause, /built-in name \([^)]*\)/)) {
          list = substr(clause, RSTART, RLENGTH)
          sub(/^built-in name \(/, "", list); sub(/\)$/, "", list)
          gsub(/, */, " ", list)
          kind = "names"; values = list
        } else if (clause ~ /FOLDER|[Ff]older|[Dd]irectory/) {
          kind = "dir"
        } else if (clause ~ /[Ff]ile/) {
          kind = "file"
        }
        if ((kind == "names" || kind == "file") && match(clause, /[A-Z][A-Z0-9]+ [Ff]ile/)) {
          upper = substr(clause, RSTART, RLENGTH)
          sub(/ .*/, "", upper)
          ext = tolower(upper)
        }
      }
      if (section == "pos") {
        printf "pos\t%s\t-\t1\t%s\t%s\t%s\t%s\n", names, kind, orempty(values), orempty(ext), desc
        return
      }
      m = split(names, parts, ",")
      shorts = ""; longs = ""
      for (i = 1; i <= m; i++) {
        if (parts[i] ~ /^--/) longs = longs (longs == "" ? "" : " ") parts[i]
        else if (parts[i] ~ /^-/) shorts = shorts (shorts == "" ? "" : " ") parts[i]
      }
      printf "opt\t%s\t%s\t%d\t%s\t%s\t%s\t%s\n", orempty(shorts), orempty(longs), takes, kind,
             orempty(values), orempty(ext), desc
    }
    { lines[NR] = $0 }
    END {
      section = ""
      for (i = 1; i <= NR; i++) {
        line = lines[i]
        if (line ~ /^Positionals:/) { section = "pos"; continue }
        if (line ~ /^Options:/) { section = "opt"; continue }
        if (line ~ /^[^ ]/) { section = ""; continue }
        if (section == "" || line !~ /^  [^ ]/) continue
        if (i < NR && lines[i + 1] ~ /^    +[^ ]/) {
          emit(section, line, lines[i + 1]); i++
        } else {
          emit(section, substr(line, 1, 30), substr(line, 31))
        }
      }
    }'
}

tools=()
for binary in "$@"; do
  tool=$(basename "$binary")
  if ! "$binary" --help >"$work/$tool.help" 2>&1; then
    echo "$0: error: '$binary --help' failed" >&2
    exit 1
  fi
  parse_help <"$work/$tool.help" >"$work/$tool.tsv"
  grep -q '^opt' "$work/$tool.tsv" || { echo "$0: error: no options in '$binary --help'" >&2; exit 1; }
  tools+=("$tool")
done
mapfile -t tools < <(printf '%s\n' "${tools[@]}" | sort -u)

ident() { local s=${1//-/_}; printf '%s' "${s//[^A-Za-z0-9_]/_}"; }
# Words of a space-separated field, "-" meaning none.
words() { [[ $1 == - ]] || printf '%s' "$1"; }
# The description's first clause, for the short descriptions of zsh and fish.
clause() { local d=${1%%;*}; printf '%s' "$d"; }

# ---- bash ------------------------------------------------------------------------------
{
  cat <<'EOF'
# Bash completion for the StyleVR toolkit.
# Generated by completions/generate.sh from the tools' --help; do not edit.
#   source completions/stylevr.bash

# _stylevr_compgen KIND VALUES EXT CUR: fills COMPREPLY for one value.
_stylevr_compgen() {
  local kind=$1 values=$2 ext=$3 cur=$4
  COMPREPLY=()
  case $kind in
    choice)
      mapfile -t COMPREPLY < <(compgen -W "$values" -- "$cur") ;;
    dir)
      compopt -o filenames 2>/dev/null
      mapfile -t COMPREPLY < <(compgen -d -- "$cur") ;;
    file | names)
      compopt -o filenames 2>/dev/null
      [[ -n $values ]] && mapfile -t COMPREPLY < <(compgen -W "$values" -- "$cur")
      if [[ -n $ext ]]; then
        mapfile -t -O "${#COMPREPLY[@]}" COMPREPLY < <(compgen -f -X "!*.$ext" -- "$cur")
        mapfile -t -O "${#COMPREPLY[@]}" COMPREPLY < <(compgen -d -- "$cur")
      else
        mapfile -t -O "${#COMPREPLY[@]}" COMPREPLY < <(compgen -f -- "$cur")
      fi ;;
  esac
  return 0
}

# _stylevr_words: sets cur and prev, joining "--option=value" that bash splits at "=".
_stylevr_words() {
  cur=${COMP_WORDS[COMP_CWORD]}
  prev=
  ((COMP_CWORD > 0)) && prev=${COMP_WORDS[COMP_CWORD - 1]}
  if [[ $cur == = ]] && ((COMP_CWORD > 0)); then
    cur=
  elif [[ $prev == = ]] && ((COMP_CWORD > 1)); then
    prev=${COMP_WORDS[COMP_CWORD - 2]}
  fi
}
EOF
  for tool in "${tools[@]}"; do
    fn=_stylevr_$(ident "$tool")
    all=()
    printf '\n%s() {\n' "$fn"
    printf '  local cur prev\n  _stylevr_words\n  case $prev in\n'
    while IFS=$'\t' read -r rec shorts longs takes kind values ext desc; do
      [[ $rec == opt ]] || continue
      names=($(words "$shorts") $(words "$longs"))
      all+=("${names[@]}")
      ((takes)) || continue
      pattern=$(IFS='|'; printf '%s' "${names[*]}")
      if [[ $kind == none ]]; then
        printf '    %s) return 0 ;;\n' "$pattern"
      else
        printf '    %s) _stylevr_compgen %s %q %q "$cur"; return 0 ;;\n' \
          "$pattern" "$kind" "$(words "$values")" "$(words "$ext")"
      fi
    done <"$work/$tool.tsv"
    printf '  esac\n'
    printf '  if [[ $cur == -* ]]; then\n'
    printf '    mapfile -t COMPREPLY < <(compgen -W %q -- "$cur")\n' "${all[*]}"
    printf '    return 0\n  fi\n'
    pos=$(awk -F'\t' '$1 == "pos" { print; exit }' "$work/$tool.tsv")
    if [[ -n $pos ]]; then
      IFS=$'\t' read -r rec name _ takes kind values ext desc <<<"$pos"
      printf '  _stylevr_compgen %s %q %q "$cur"\n' "$kind" "$(words "$values")" "$(words "$ext")"
    else
      printf '  COMPREPLY=()\n'
    fi
    printf '}\ncomplete -F %s %s\n' "$fn" "$tool"
  done
} >"$work/stylevr.bash"

# ---- zsh -------------------------------------------------------------------------------
zq() {  # text for inside single quotes and _arguments brackets
  local s=$1
  s=${s//\'/\'\\\'\'}
  s=${s//\[/\\[}
  s=${s//\]/\\]}
  s=${s//:/\\:}
  printf '%s' "$s"
}
{
  printf '#compdef %s\n' "${tools[*]}"
  cat <<'EOF'
# Zsh completion for the StyleVR toolkit.
# Generated by completions/generate.sh from the tools' --help; do not edit.
# Put this file, named _stylevr, in a folder of $fpath.
EOF
  for tool in "${tools[@]}"; do
    fn=_stylevr_$(ident "$tool")
    specs=()
    helpers=()
    while IFS=$'\t' read -r rec shorts longs takes kind values ext desc; do
      names=($(words "$shorts") $(words "$longs"))
      msg=value
      action=' '
      case $kind in
        choice) msg=value; action="($(words "$values"))" ;;
        dir) msg=folder; action='_files -/' ;;
        file)
          msg=file
          if [[ $ext != - ]]; then action="_files -g \"*.$ext\""; else action=_files; fi ;;
        names)
          msg=value
          long=${longs%% *}
          helper=${fn}_$(ident "${long#--}")
          files='_files'
          [[ $ext != - ]] && files="_files -g \"*.$ext\""
          helpers+=("$helper() {
  _alternative 'names:built-in name:($(words "$values"))' 'files:file:$files'
}")
          action=$helper ;;
      esac
      if [[ $rec == pos ]]; then
        specs+=("'1:$(zq "$(clause "$desc")"):$action'")
        continue
      fi
      explanation="[$(zq "$(clause "$desc")")]"
      exclusion=""
      if [[ ${#names[@]} -gt 1 ]]; then exclusion="(${names[*]})"; fi
      [[ ${names[0]} == -h || ${names[0]} == --help || ${names[0]} == --version ]] && exclusion="(- *)"
      argument=""
      ((takes)) && argument=":$msg:$action"
      for name in "${names[@]}"; do
        suffix=""
        if ((takes)); then
          if [[ $name == --* ]]; then suffix="="; else suffix="+"; fi
        fi
        specs+=("'$exclusion$name$suffix$explanation$argument'")
      done
    done <"$work/$tool.tsv"
    printf '\n'
    for helper in "${helpers[@]}"; do printf '%s\n' "$helper"; done
    printf '%s() {\n  _arguments -s -S' "$fn"
    for spec in "${specs[@]}"; do printf ' \\\n    %s' "$spec"; done
    printf '\n}\n'
  done
  printf '\ncase $service in\n'
  for tool in "${tools[@]}"; do
    printf '  %s) _stylevr_%s "$@" ;;\n' "$tool" "$(ident "$tool")"
  done
  printf 'esac\n'
} >"$work/_stylevr"

# ---- fish ------------------------------------------------------------------------------
fq() {  # a fish single-quoted string
  local s=$1
  s=${s//\\/\\\\}
  s=${s//\'/\\\'}
  printf "'%s'" "$s"
}
{
  cat <<'EOF'
# Fish completion for the StyleVR toolkit.
# Generated by completions/generate.sh from the tools' --help; do not edit.
EOF
  for tool in "${tools[@]}"; do
    printf '\n'
    while IFS=$'\t' read -r rec shorts longs takes kind values ext desc; do
      if [[ $rec == pos ]]; then
        if [[ $kind == file && $ext != - ]]; then
          printf 'complete -c %s -k -a %s\n' "$tool" "$(fq "(__fish_complete_suffix .$ext)")"
        fi
        continue
      fi
      line="complete -c $tool"
      for s in $(words "$shorts"); do line+=" -s ${s#-}"; done
      for l in $(words "$longs"); do line+=" -l ${l#--}"; done
      if ((takes)); then
        case $kind in
          choice) line+=" -x -a $(fq "$(words "$values")")" ;;
          dir) line+=" -x -a $(fq "(__fish_complete_directories)")" ;;
          file)
            if [[ $ext != - ]]; then line+=" -r -F -a $(fq "(__fish_complete_suffix .$ext)")"
            else line+=" -r -F"; fi ;;
          names)
            if [[ $ext != - ]]; then
              line+=" -x -a $(fq "$(words "$values") (__fish_complete_suffix .$ext)")"
            else
              line+=" -r -F -a $(fq "$(words "$values")")"
            fi ;;
          *) line+=" -x" ;;
        esac
      fi
      line+=" -d $(fq "$(clause "$desc")")"
      printf '%s\n' "$line"
    done <"$work/$tool.tsv"
  done
} >"$work/stylevr.fish"

for file in stylevr.bash _stylevr stylevr.fish; do
  cp "$work/$file" "$out/$file.tmp.$$"
  mv "$out/$file.tmp.$$" "$out/$file"
done
