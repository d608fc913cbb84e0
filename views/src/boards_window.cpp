// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/boards_window.h"

#include <unistd.h>
#include <QFile>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>

#include <nlohmann/json.hpp>

#include "imuwb/registry/board_registry.h"

namespace imuwb::views {

namespace {
QString verdict(const std::optional<bool>& passed) {
    return !passed ? "no gate" : *passed ? "pass" : "FAIL";
}

QTableWidget* table(const QStringList& headers, QWidget* parent) {
    auto* t = new QTableWidget(0, static_cast<int>(headers.size()), parent);
    t->setHorizontalHeaderLabels(headers);
    t->setEditTriggers(QAbstractItemView::NoEditTriggers);
    t->setSelectionBehavior(QAbstractItemView::SelectRows);
    t->setSelectionMode(QAbstractItemView::SingleSelection);
    t->verticalHeader()->hide();
    t->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    t->horizontalHeader()->setStretchLastSection(true);
    return t;
}

// The drift figures a bench watches, in the history table's columns.
constexpr const char* kDriftKeys[] = {"mag_hard_iron_err_pct_field", "accel_bias_max_err_mg",
                                      "gyro_bias_max_err_dps", "accel_scale_max_err_pct"};
}  // namespace

BoardsWindow::BoardsWindow(const QString& location, QWidget* parent) : QDialog(parent) {
    setWindowTitle("Boards");
    resize(900, 480);
    auto* layout = new QVBoxLayout(this);
    where_ = new QLabel(this);
    where_->setWordWrap(true);
    layout->addWidget(where_);
    auto* split = new QSplitter(this);
    boards_ = table({"board", "profiles", "last saved (UTC)", "last"}, split);
    history_ = table({"#", "saved (UTC)", "bench", "verdict", "hard iron Δ %field", "acc bias Δ mg",
                      "gyro bias Δ °/s", "acc scale Δ %"},
                     split);
    split->setStretchFactor(1, 2);
    split->setSizes({340, 560});
    layout->addWidget(split, 1);
    auto* buttons = new QHBoxLayout;
    auto* add = new QPushButton("Add profile...", this);
    add->setToolTip("a profile file (the wizard's or calibrate's) saved under a board id");
    connect(add, &QPushButton::clicked, this, &BoardsWindow::chooseAndAdd);
    auto* close = new QPushButton("Close", this);
    connect(close, &QPushButton::clicked, this, &QDialog::accept);
    buttons->addWidget(add);
    buttons->addStretch(1);
    buttons->addWidget(close);
    layout->addLayout(buttons);
    connect(boards_, &QTableWidget::itemSelectionChanged, this, [this] {
        const auto rows = boards_->selectionModel()->selectedRows();
        if (!rows.isEmpty()) showBoard(boards_->item(rows.front().row(), 0)->text());
    });
    const QString text =
        location.isEmpty() ? QSettings().value("registry/location").toString() : location;
    try {
        const auto where = text.isEmpty() ? registry::RegistryLocation::defaultLocation()
                                          : registry::RegistryLocation::parse(text.toStdString());
        registry_ = std::make_unique<registry::BoardRegistry>(where);
        where_->setText("registry: " + QString::fromStdString(where.describe()) +
                        " (set another with imu-workbench-cli boards --registry, or "
                        "registry/location in the settings)");
    } catch (const std::exception& e) {
        error_ = e.what();
        where_->setText("no registry: " + error_);
        add->setEnabled(false);
    }
    refresh();
}

BoardsWindow::~BoardsWindow() = default;

void BoardsWindow::refresh() {
    boards_->setRowCount(0);
    if (!registry_) return;
    for (const registry::BoardSummary& b : registry_->boards()) {
        const int r = boards_->rowCount();
        boards_->insertRow(r);
        boards_->setItem(r, 0, new QTableWidgetItem(QString::fromStdString(b.id)));
        boards_->setItem(r, 1, new QTableWidgetItem(QString::number(b.profiles)));
        boards_->setItem(r, 2, new QTableWidgetItem(QString::fromStdString(b.last_saved_utc)));
        boards_->setItem(r, 3, new QTableWidgetItem(verdict(b.last_passed)));
    }
}

void BoardsWindow::showBoard(const QString& id) {
    history_->setRowCount(0);
    if (!registry_) return;
    for (const registry::ProfileRecord& p : registry_->history(id.toStdString())) {
        const int r = history_->rowCount();
        history_->insertRow(r);
        history_->setItem(r, 0, new QTableWidgetItem(QString::number(p.id)));
        history_->setItem(r, 1, new QTableWidgetItem(QString::fromStdString(p.saved_utc)));
        history_->setItem(r, 2, new QTableWidgetItem(QString::fromStdString(p.bench)));
        history_->setItem(r, 3, new QTableWidgetItem(verdict(p.passed)));
        const nlohmann::json drift =
            p.drift_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(p.drift_json);
        int column = 4;
        for (const char* key : kDriftKeys) {
            const bool has = drift.contains(key) && drift[key].is_number();
            const QString none = p.drift_json.empty() ? (column == 4 ? "first profile" : "") : "-";
            history_->setItem(r, column++,
                              new QTableWidgetItem(
                                  has ? QString::number(drift[key].get<double>(), 'f', 3) : none));
        }
    }
}

QString BoardsWindow::addProfile(const QString& path, const QString& board_id) {
    if (!registry_) return "no registry: " + error_;
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) return path + ": " + f.errorString();
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    try {
        registry_->add(board_id.toStdString(), f.readAll().toStdString(), host);
    } catch (const std::exception& e) {
        return e.what();
    }
    refresh();
    showBoard(board_id);
    return {};
}

void BoardsWindow::chooseAndAdd() {
    const QString path =
        QFileDialog::getOpenFileName(this, "Add a profile to the registry", {}, "Profile (*.json)");
    if (path.isEmpty()) return;
    QString suggested;
    QFile f(path);
    if (f.open(QIODevice::ReadOnly)) {
        const auto j = nlohmann::json::parse(f.readAll().toStdString(), nullptr, false);
        if (j.is_object() && j.contains("board") && j["board"].is_string())
            suggested = QString::fromStdString(j["board"].get<std::string>());
    }
    bool ok = false;
    const QString id = QInputDialog::getText(
        this, "Board id",
        "The board's serial number (1-64 of A-Z a-z 0-9 . _ - :):", QLineEdit::Normal, suggested,
        &ok);
    if (!ok) return;
    if (const QString why = addProfile(path, id.trimmed()); !why.isEmpty())
        QMessageBox::warning(this, "Boards", why);
}

}  // namespace imuwb::views
