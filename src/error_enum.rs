//! [`error_enum!`]: an error enum whose leading variants each wrap another stage's error
//! unchanged (its message and its diagnostic: code, help, labels).

/// Declares an error enum (its attributes written as usual) whose `transparent { … }`
/// variants `V(T)` become `#[error(transparent)] #[diagnostic(transparent)] V(#[from] T)`
/// ahead of the other variants, which are written as in a plain enum. The word
/// `transparent` heading the block is the one the attributes use: thiserror and miette
/// only accept it from the call site, not spelled inside the macro.
///
/// ```ignore
/// error_enum! {
///     #[derive(Debug, thiserror::Error, miette::Diagnostic)]
///     pub enum E {
///         transparent {
///             /// A doc comment stays on its variant.
///             Inputs(InputError),
///         }
///         #[error("…")]
///         Other,
///     }
/// }
/// ```
macro_rules! error_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $transparent:ident { $( $(#[$vmeta:meta])* $variant:ident($source:ty) ),* $(,)? }
            $($rest:tt)*
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $(
                $(#[$vmeta])*
                #[error($transparent)]
                #[diagnostic($transparent)]
                $variant(#[from] $source),
            )*
            $($rest)*
        }
    };
}

pub(crate) use error_enum;
