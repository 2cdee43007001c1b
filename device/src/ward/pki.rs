//! The ward's certificates: a certificate authority of its own (`rehab pki init`), one certificate
//! per participant (`rehab pki issue --role ROLE NAME`), and the check each participant runs on
//! its own files before it opens a link ([`check_identity`]).
//!
//! Keys are ECDSA P-256 (rcgen's default, what rustls and zenoh's TLS link accept); private keys
//! are written readable by their owner only. A participant's certificate is valid for
//! [`DEFAULT_VALID_DAYS`] unless told otherwise; the CA for ten times that.

use super::{Role, WardError, check_name};
use rcgen::{
    BasicConstraints, CertificateParams, DistinguishedName, DnType, ExtendedKeyUsagePurpose, IsCa,
    Issuer, KeyPair, KeyUsagePurpose, PublicKeyData,
};
use std::path::{Path, PathBuf};
use time::{Duration, OffsetDateTime};

/// Days a participant's certificate is valid by default (a year: renewed at the yearly check).
pub const DEFAULT_VALID_DAYS: u32 = 365;
/// The CA's certificate file in a PKI directory.
pub const CA_CERT: &str = "ca.pem";
/// The CA's private key file in a PKI directory.
pub const CA_KEY: &str = "ca.key";

/// The files of one participant's identity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IdentityFiles {
    /// The ward CA's certificate (PEM).
    pub ca: PathBuf,
    /// The participant's certificate (PEM).
    pub cert: PathBuf,
    /// The participant's private key (PEM, PKCS#8).
    pub key: PathBuf,
}

impl IdentityFiles {
    /// The files `rehab pki issue` writes for participant `name` in `role` under `dir`.
    pub fn in_dir(dir: &Path, role: Role, name: &str) -> Self {
        let stem = format!("{}-{name}", role.name());
        Self {
            ca: dir.join(CA_CERT),
            cert: dir.join(format!("{stem}.pem")),
            key: dir.join(format!("{stem}.key")),
        }
    }
}

fn rcgen_error(what: &str) -> impl FnOnce(rcgen::Error) -> WardError + '_ {
    move |e| WardError::invalid(what, e.to_string())
}

fn write_file(path: &Path, text: &str, private: bool) -> Result<(), WardError> {
    use std::io::Write as _;
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    if private {
        use std::os::unix::fs::OpenOptionsExt as _;
        options.mode(0o600);
    }
    #[cfg(not(unix))]
    let _ = private;
    let mut file = options.open(path).map_err(WardError::io(path))?;
    file.write_all(text.as_bytes()).map_err(WardError::io(path))
}

fn read(path: &Path) -> Result<String, WardError> {
    std::fs::read_to_string(path).map_err(WardError::io(path))
}

/// Creates the ward's certificate authority in `dir` (`ca.pem`, `ca.key`). Refuses to replace an
/// existing one: every certificate of the ward hangs on it.
pub fn init(dir: &Path, ward: &str, valid_days: u32) -> Result<PathBuf, WardError> {
    check_name(ward)?;
    std::fs::create_dir_all(dir).map_err(WardError::io(dir))?;
    let (cert_path, key_path) = (dir.join(CA_CERT), dir.join(CA_KEY));
    if key_path.exists() || cert_path.exists() {
        return Err(WardError::invalid(
            cert_path.display().to_string(),
            "a ward CA is already there; remove it by hand to start a new ward (every \
             certificate it issued stops working)",
        ));
    }
    let key = KeyPair::generate().map_err(rcgen_error("generating the CA key"))?;
    let mut params = CertificateParams::default();
    params.distinguished_name = DistinguishedName::new();
    params
        .distinguished_name
        .push(DnType::CommonName, format!("rehab ward CA {ward}"));
    params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    let now = OffsetDateTime::now_utc();
    params.not_before = now - Duration::hours(1);
    params.not_after = now + Duration::days(i64::from(valid_days) * 10);
    let cert = params
        .self_signed(&key)
        .map_err(rcgen_error("signing the CA"))?;
    write_file(&key_path, &key.serialize_pem(), true)?;
    write_file(&cert_path, &cert.pem(), false)?;
    Ok(cert_path)
}

/// Issues the certificate of participant `name` in `role`, signed by the CA in `dir`, valid from
/// an hour ago (clocks differ) for `valid_days`. `hosts`: the names and addresses a router is
/// reached at (ignored for the other roles).
pub fn issue(
    dir: &Path,
    role: Role,
    name: &str,
    hosts: &[String],
    valid_days: u32,
) -> Result<IdentityFiles, WardError> {
    let now = OffsetDateTime::now_utc();
    let validity = (
        now - Duration::hours(1),
        now + Duration::days(i64::from(valid_days)),
    );
    issue_valid(dir, role, name, hosts, validity)
}

/// [`issue`] with the validity given: (not before, not after).
pub fn issue_valid(
    dir: &Path,
    role: Role,
    name: &str,
    hosts: &[String],
    (not_before, not_after): (OffsetDateTime, OffsetDateTime),
) -> Result<IdentityFiles, WardError> {
    check_name(name)?;
    let files = IdentityFiles::in_dir(dir, role, name);
    let ca_key =
        KeyPair::from_pem(&read(&dir.join(CA_KEY))?).map_err(rcgen_error("reading the CA key"))?;
    let issuer = Issuer::from_ca_cert_pem(&read(&files.ca)?, ca_key)
        .map_err(rcgen_error("reading the CA certificate"))?;
    let sans = if role == Role::Router {
        if hosts.is_empty() {
            return Err(WardError::invalid(
                "router certificate",
                "name the router's hosts (--host): the others check them on connect",
            ));
        }
        hosts.to_vec()
    } else {
        Vec::new()
    };
    let mut params = CertificateParams::new(sans).map_err(rcgen_error("the router's hosts"))?;
    params.distinguished_name = DistinguishedName::new();
    params
        .distinguished_name
        .push(DnType::CommonName, role.common_name(name));
    params.is_ca = IsCa::ExplicitNoCa;
    params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
    params.extended_key_usages = match role {
        Role::Router => vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ],
        _ => vec![ExtendedKeyUsagePurpose::ClientAuth],
    };
    params.use_authority_key_identifier_extension = true;
    params.not_before = not_before;
    params.not_after = not_after;
    let key = KeyPair::generate().map_err(rcgen_error("generating the key"))?;
    let cert = params
        .signed_by(&key, &issuer)
        .map_err(rcgen_error("signing the certificate"))?;
    write_file(&files.key, &key.serialize_pem(), true)?;
    write_file(&files.cert, &cert.pem(), false)?;
    Ok(files)
}

/// Who a checked certificate says its holder is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// The role.
    pub role: Role,
    /// The name.
    pub name: String,
    /// Seconds since the Unix epoch at which the certificate expires.
    pub not_after_unix: i64,
}

/// Checks one participant's files before any link is opened, so a bad set-up is refused with its
/// reason instead of failing every TLS handshake: the CA and the certificate parse and are valid
/// now, the certificate was signed by that CA, the private key is the certificate's, and the
/// common name is `ROLE:NAME`.
pub fn check_identity(files: &IdentityFiles) -> Result<Identity, WardError> {
    let ca_pem = pem_certificate(&files.ca)?;
    let ca = parse_certificate(&files.ca, &ca_pem)?;
    let cert_pem = pem_certificate(&files.cert)?;
    let cert = parse_certificate(&files.cert, &cert_pem)?;
    let name_of = |p: &Path| p.display().to_string();
    for (path, c) in [(&files.ca, &ca), (&files.cert, &cert)] {
        let validity = c.validity();
        let now = x509_parser::time::ASN1Time::now();
        if now > validity.not_after {
            return Err(WardError::invalid(
                name_of(path),
                format!(
                    "the certificate expired on {}: issue a new one (rehab pki issue)",
                    validity.not_after
                ),
            ));
        }
        if now < validity.not_before {
            return Err(WardError::invalid(
                name_of(path),
                format!(
                    "the certificate is not valid before {} (is this machine's clock right?)",
                    validity.not_before
                ),
            ));
        }
    }
    if cert.issuer() != ca.subject() || cert.verify_signature(Some(ca.public_key())).is_err() {
        return Err(WardError::invalid(
            name_of(&files.cert),
            format!(
                "not signed by the ward's CA {} (issued by {}): issue it from this ward's PKI",
                files.ca.display(),
                cert.issuer()
            ),
        ));
    }
    let key = KeyPair::from_pem(&read(&files.key)?)
        .map_err(|e| WardError::invalid(name_of(&files.key), format!("not a private key: {e}")))?;
    if key.subject_public_key_info() != cert.public_key().raw {
        return Err(WardError::invalid(
            name_of(&files.key),
            format!(
                "this key does not belong to the certificate {} (a key from another issue?)",
                files.cert.display()
            ),
        ));
    }
    let cn = cert
        .subject()
        .iter_common_name()
        .next()
        .and_then(|a| a.as_str().ok())
        .ok_or_else(|| WardError::invalid(name_of(&files.cert), "no common name"))?;
    let (role, name) = Role::parse_common_name(cn)
        .map_err(|e| WardError::invalid(name_of(&files.cert), e.to_string()))?;
    Ok(Identity {
        role,
        name,
        not_after_unix: cert.validity().not_after.timestamp(),
    })
}

/// The first certificate of a PEM file, decoded.
fn pem_certificate(path: &Path) -> Result<x509_parser::pem::Pem, WardError> {
    let bytes = std::fs::read(path).map_err(WardError::io(path))?;
    x509_parser::pem::parse_x509_pem(&bytes)
        .map(|(_, pem)| pem)
        .map_err(|e| {
            WardError::invalid(
                path.display().to_string(),
                format!("not a PEM certificate: {e}"),
            )
        })
}

fn parse_certificate<'a>(
    path: &Path,
    pem: &'a x509_parser::pem::Pem,
) -> Result<x509_parser::certificate::X509Certificate<'a>, WardError> {
    pem.parse_x509().map_err(|e| {
        WardError::invalid(
            path.display().to_string(),
            format!("not an X.509 certificate: {e}"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rehab-pki-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn an_issued_certificate_checks_and_says_who_holds_it() {
        let d = dir("ok");
        init(&d, "unit3", 365).unwrap();
        assert!(
            init(&d, "unit3", 365).is_err(),
            "a second CA over the first"
        );
        let files = issue(&d, Role::Station, "bed1", &[], 30).unwrap();
        let id = check_identity(&files).unwrap();
        assert_eq!((id.role, id.name.as_str()), (Role::Station, "bed1"));
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let mode = std::fs::metadata(&files.key).unwrap().permissions().mode();
            assert_eq!(mode & 0o077, 0, "private key readable by others: {mode:o}");
        }
        let router = issue(&d, Role::Router, "ward", &["127.0.0.1".into()], 30).unwrap();
        assert_eq!(check_identity(&router).unwrap().role, Role::Router);
        assert!(issue(&d, Role::Router, "ward2", &[], 30).is_err());
    }

    #[test]
    fn expired_foreign_and_mismatched_certificates_are_refused_with_the_reason() {
        let d = dir("bad");
        init(&d, "unit3", 365).unwrap();
        let now = OffsetDateTime::now_utc();
        let old = (now - Duration::days(10), now - Duration::days(1));
        let expired = issue_valid(&d, Role::Console, "old", &[], old).unwrap();
        let e = check_identity(&expired).unwrap_err().to_string();
        assert!(
            e.contains("expired") && e.contains("console-old.pem"),
            "{e}"
        );

        let other = dir("other");
        init(&other, "elsewhere", 365).unwrap();
        let foreign = issue(&other, Role::Console, "intruder", &[], 30).unwrap();
        let mut files = foreign.clone();
        files.ca = d.join(CA_CERT);
        let e = check_identity(&files).unwrap_err().to_string();
        assert!(e.contains("not signed by the ward's CA"), "{e}");

        let mine = issue(&d, Role::Console, "therapist", &[], 30).unwrap();
        let mixed = IdentityFiles {
            key: expired.key.clone(),
            ..mine
        };
        let e = check_identity(&mixed).unwrap_err().to_string();
        assert!(e.contains("does not belong"), "{e}");

        std::fs::write(&mixed.cert, "-----BEGIN CERTIFICATE-----\nAAAA").unwrap();
        assert!(check_identity(&mixed).is_err());
    }
}
