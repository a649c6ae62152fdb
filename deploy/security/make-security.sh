#!/usr/bin/env bash
# Creates DDS Security material for the teleop nodes with openssl: one CA (identity and
# permissions), an identity certificate + key per node, signed governance and permissions
# documents, and per-node profiles for Fast DDS (XML) and Cyclone DDS (XML).
#
# Usage: deploy/security/make-security.sh OUT_DIR [node ...]    (default nodes: leader follower delay)
# Then run a node with its profile:
#   FASTRTPS_DEFAULT_PROFILES_FILE=OUT_DIR/leader/fastdds.xml  teleop_leader --dds fastdds ...
#   CYCLONEDDS_URI=file://OUT_DIR/follower/cyclonedds.xml      teleop_follower --dds cyclonedds ...
# Both vendors use the OMG builtin plugins (PKI-DH authentication, Access-Permissions,
# AES-GCM-GMAC), so a secured Fast DDS node talks to a secured Cyclone DDS node.
set -euo pipefail

OUT=${1:?usage: make-security.sh OUT_DIR [node ...]}
shift || true
NODES=("$@")
[ ${#NODES[@]} -gt 0 ] || NODES=(leader follower delay)
DOMAIN_MAX=${TELEOP_SECURITY_DOMAIN_MAX:-230}
DAYS=${TELEOP_SECURITY_DAYS:-3650}

mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
cd "$OUT"

# 1. Certificate authority (ECDSA P-256: supported by both vendors' PKI-DH).
if [ ! -f ca.key ]; then
  openssl ecparam -name prime256v1 -genkey -noout -out ca.key
  openssl req -x509 -new -key ca.key -sha256 -days "$DAYS" -out ca.pem \
    -subj "/C=NL/O=teleop/CN=teleop CA"
fi

# 2. Governance: authenticated, access-controlled, encrypted discovery and data.
cat > governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>${DOMAIN_MAX}</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.pem -inkey ca.key

# 3. Identities and permissions, one per node.
for node in "${NODES[@]}"; do
  mkdir -p "$node"
  subject="/C=NL/O=teleop/CN=${node}"
  subject_dn="CN=${node},O=teleop,C=NL"
  if [ ! -f "$node/identity.key" ]; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$node/identity.key"
    openssl req -new -key "$node/identity.key" -out "$node/identity.csr" -subj "$subject"
    openssl x509 -req -in "$node/identity.csr" -CA ca.pem -CAkey ca.key -CAcreateserial \
      -days "$DAYS" -sha256 -out "$node/identity.pem" 2>/dev/null
    rm -f "$node/identity.csr"
  fi
  not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
  not_after=$(date -u -d "+${DAYS} days" +%Y-%m-%dT%H:%M:%S)
  cat > "$node/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${node}_grant">
      <subject_name>${subject_dn}</subject_name>
      <validity><not_before>${not_before}</not_before><not_after>${not_after}</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>${DOMAIN_MAX}</max></id_range></domains>
        <publish><topics><topic>rt/teleop/*</topic></topics></publish>
        <subscribe><topics><topic>rt/teleop/*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  openssl smime -sign -in "$node/permissions.xml" -text -out "$node/permissions.p7s" \
    -signer ca.pem -inkey ca.key

  cat > "$node/fastdds.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="teleop_secure_${node}" is_default_profile="true">
    <rtps>
      <propertiesPolicy>
        <properties>
          <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name><value>file://${OUT}/ca.pem</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name><value>file://${OUT}/${node}/identity.pem</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name><value>file://${OUT}/${node}/identity.key</value></property>
          <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name><value>file://${OUT}/ca.pem</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.governance</name><value>file://${OUT}/governance.p7s</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name><value>file://${OUT}/${node}/permissions.p7s</value></property>
          <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
        </properties>
      </propertiesPolicy>
    </rtps>
  </participant>
</profiles>
XML

  cat > "$node/cyclonedds.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>50</MaxAutoParticipantIndex></Discovery>
    <Security>
      <Authentication>
        <Library path="dds_security_auth" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCertificate>file://${OUT}/${node}/identity.pem</IdentityCertificate>
        <IdentityCA>file://${OUT}/ca.pem</IdentityCA>
        <PrivateKey>file://${OUT}/${node}/identity.key</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="dds_security_ac" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <Governance>file://${OUT}/governance.p7s</Governance>
        <PermissionsCA>file://${OUT}/ca.pem</PermissionsCA>
        <Permissions>file://${OUT}/${node}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="dds_security_crypto" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
XML
done
chmod 600 ./*.key ./*/identity.key
echo "make-security: material for ${NODES[*]} in $OUT"
