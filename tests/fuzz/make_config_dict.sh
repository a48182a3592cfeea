#!/usr/bin/env bash
# Writes tests/fuzz/config.dict, the libFuzzer dictionary of fuzz_config:
# every field and enum value name of idl/config.proto, and the text-format
# and --set tokens. Run again after changing config.proto.
set -euo pipefail
cd "$(dirname "$0")/../.."
{
  echo "# libFuzzer dictionary of fuzz_config, written by tests/fuzz/make_config_dict.sh"
  echo "# from idl/config.proto (field names, enum value names) plus syntax tokens."
  grep -oE "^\s*(optional|repeated)?\s*[A-Za-z0-9_.]+\s+[a-z_0-9]+\s*=\s*[0-9]+" idl/config.proto |
    awk '{print $(NF-2)}' | sort -u | sed 's/.*/"&"/'
  grep -oE "^\s*[A-Z_0-9]+\s*=\s*[0-9]+;" idl/config.proto | awk '{print $1}' | sort -u | sed 's/.*/"&"/'
  for t in '{' '}' ':' '#set ' '=' '.' ',' 'true' 'false' 'inf' '-inf' 'nan' '1e308' '-1' '0' \
           '2147483648' '18446744073709551616'; do
    echo "\"$t\""
  done
} > tests/fuzz/config.dict
