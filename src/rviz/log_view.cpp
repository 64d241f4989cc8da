#include "log_view.hpp"

#include <QDateTime>
#include <QPlainTextEdit>
#include <QVBoxLayout>

namespace laam_correction {

LogView::LogView(QWidget* parent) : QGroupBox("Log", parent) {
  auto* lv = new QVBoxLayout(this);
  text_ = new QPlainTextEdit;
  text_->setReadOnly(true);
  text_->setMaximumBlockCount(1000);
  text_->setMinimumHeight(120);
  text_->setObjectName("log");
  lv->addWidget(text_);
}

void LogView::append(LogSeverity severity, const QString& text) {
  const QString stamp = QDateTime::currentDateTime().toString("HH:mm:ss");
  QString colour = "black";
  if (severity == LogSeverity::Warn) colour = "#a06000";
  if (severity == LogSeverity::Error) colour = "#c00000";
  text_->appendHtml(QString("<span style=\"color:%1\">%2 %3</span>").arg(colour, stamp, text.toHtmlEscaped()));
}

}  // namespace laam_correction
