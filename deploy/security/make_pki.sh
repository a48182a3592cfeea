#!/usr/bin/env bash
# Creates everything DDS Security needs for a secure dtd3 run (docs/SECURITY.md):
#
#   deploy/security/make_pki.sh DIR [--org NAME] [--days N] [--domains A-B]
#
#   DIR/identity_ca.pem      trust anchor of the participants' identities
#   DIR/permissions_ca.pem   signer of governance and permissions documents
#   DIR/governance.p7s       what is protected on the domains (signed)
#   DIR/<role>/cert.pem      the role's identity (CN=<role>), signed by the identity CA
#   DIR/<role>/key.pem       its private key (mode 600)
#   DIR/<role>/permissions.p7s   what the role may publish and subscribe (signed)
#   DIR/private/             the two CAs' keys (mode 700; not needed at run time)
# for the roles learner, replay, actor and observer (dtd3 monitor, the
# status reader of dtd3 launch, benches' monitors: read only).
#
# Who may write what (every topic is "<run_namespace>/<name>"):
#   learner   weights, sample_requests, priorities, status
#   replay    sample_batches, insert_credits, status
#   actor     transitions, episodes, atrem_samples, status
#   observer  nothing
# and each role reads what its process reads (the observer reads status).
# Protection (governance): payloads of transitions, sample_batches,
# atrem_samples, episodes, priorities, sample_requests, insert_credits and
# status are encrypted (AES-GCM, data only: RTPS headers and discovery stay
# in clear); weights are signed (GMAC: integrity and origin, not secrecy).
# Only authenticated participants join; reads and writes are access
# controlled on every topic.
#
# Keys are ECDSA P-256 with SHA-256. Run it again to make a new PKI (the
# directory is replaced). Needs openssl.
set -euo pipefail

usage() { sed -n '2,27p' "$0"; }
DIR=""
ORG="dtd3"
DAYS=3650
DOMAINS="0-232"
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --org) ORG="$2"; shift 2 ;;
    --days) DAYS="$2"; shift 2 ;;
    --domains) DOMAINS="$2"; shift 2 ;;
    -*) echo "make_pki: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) if [ -n "$DIR" ]; then echo "make_pki: one DIR only (got '$DIR' and '$1')" >&2; exit 2; fi; DIR="$1"; shift ;;
  esac
done
[ -n "$DIR" ] || { usage >&2; exit 2; }
[[ "$DAYS" =~ ^[1-9][0-9]*$ ]] || { echo "make_pki: --days ($DAYS) must be a positive integer" >&2; exit 2; }
[[ "$DOMAINS" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "make_pki: --domains ($DOMAINS) must be A-B, e.g. 0-232" >&2; exit 2; }
DMIN=${BASH_REMATCH[1]}; DMAX=${BASH_REMATCH[2]}
[[ "$ORG" =~ ^[A-Za-z0-9._-]+$ ]] || { echo "make_pki: --org ($ORG) must be letters, digits, '.', '_' or '-'" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make_pki: openssl is missing (deploy/install_deps.sh installs it)" >&2; exit 1; }

TMP="$DIR.tmp.$$"
rm -rf "$TMP"
mkdir -p "$TMP/private"
chmod 700 "$TMP/private"
trap 'rm -rf "$TMP"' EXIT

CA_EXT="$TMP/private/ca_ext.cnf"
cat > "$CA_EXT" <<CNF
[req]
distinguished_name = dn
[dn]
[ca]
basicConstraints = critical,CA:TRUE
keyUsage = critical,keyCertSign,cRLSign,digitalSignature
subjectKeyIdentifier = hash
[leaf]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature,keyAgreement
CNF

make_ca() {  # name CN
  openssl ecparam -name prime256v1 -genkey -noout -out "$TMP/private/$1_key.pem" 2>/dev/null
  openssl req -x509 -new -sha256 -key "$TMP/private/$1_key.pem" -days "$DAYS" -subj "/C=US/O=$ORG/CN=$2" \
    -config "$CA_EXT" -extensions ca -out "$TMP/$1.pem"
}
make_ca identity_ca "$ORG identity CA"
make_ca permissions_ca "$ORG permissions CA"

NOW=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
UNTIL=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)

sign() {  # in.xml out.p7s
  openssl smime -sign -in "$1" -text -out "$2" -signer "$TMP/permissions_ca.pem" -inkey "$TMP/private/permissions_ca_key.pem"
}

topic_rule() {  # expression data_protection
  cat <<XML
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>false</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>$2</data_protection_kind>
        </topic_rule>
XML
}

{
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$DMIN</min><max>$DMAX</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>NONE</discovery_protection_kind>
      <liveliness_protection_kind>NONE</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
XML
  topic_rule "*/weights" SIGN
  topic_rule "*" ENCRYPT
  cat <<XML
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
} > "$TMP/private/governance.xml"
sign "$TMP/private/governance.xml" "$TMP/governance.p7s"

topics() { for t in "$@"; do echo "              <topic>*/$t</topic>"; done; }

grant() {  # role "published topics" "subscribed topics"
  local role=$1 pub=$2 sub=$3
  mkdir -p "$TMP/$role"
  openssl ecparam -name prime256v1 -genkey -noout -out "$TMP/$role/key.pem" 2>/dev/null
  chmod 600 "$TMP/$role/key.pem"
  openssl req -new -sha256 -key "$TMP/$role/key.pem" -subj "/C=US/O=$ORG/CN=$role" -out "$TMP/private/$role.csr"
  openssl x509 -req -sha256 -in "$TMP/private/$role.csr" -CA "$TMP/identity_ca.pem" \
    -CAkey "$TMP/private/identity_ca_key.pem" -CAcreateserial -days "$DAYS" \
    -extfile "$CA_EXT" -extensions leaf -out "$TMP/$role/cert.pem" 2>/dev/null
  local subject
  subject=$(openssl x509 -in "$TMP/$role/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  {
    cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$role">
      <subject_name>$subject</subject_name>
      <validity><not_before>$NOW</not_before><not_after>$UNTIL</not_after></validity>
XML
    if [ -n "$pub$sub" ]; then
      echo "      <allow_rule>"
      echo "        <domains><id_range><min>$DMIN</min><max>$DMAX</max></id_range></domains>"
      if [ -n "$pub" ]; then
        echo "        <publish><topics>"
        # shellcheck disable=SC2086
        topics $pub
        echo "        </topics></publish>"
      fi
      if [ -n "$sub" ]; then
        echo "        <subscribe><topics>"
        # shellcheck disable=SC2086
        topics $sub
        echo "        </topics></subscribe>"
      fi
      echo "      </allow_rule>"
    fi
    cat <<XML
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  } > "$TMP/private/permissions_$role.xml"
  sign "$TMP/private/permissions_$role.xml" "$TMP/$role/permissions.p7s"
}

grant learner "weights sample_requests priorities status" "sample_batches episodes atrem_samples"
grant replay "sample_batches insert_credits status" "transitions sample_requests priorities"
grant actor "transitions episodes atrem_samples status" "weights insert_credits"
grant observer "" "status"

rm -f "$TMP"/*.srl "$TMP/private"/*.srl
rm -rf "$DIR"
mv "$TMP" "$DIR"
trap - EXIT
echo "make_pki: identities and permissions for learner, replay, actor and observer in $DIR (valid $DAYS days, domains $DMIN-$DMAX)"
